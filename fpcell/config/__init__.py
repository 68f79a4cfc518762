"""Stage configuration: YAML files with one section per stage, defaults, ``--set`` overrides."""

from fpcell.config.dump import dump_config
from fpcell.config.loader import load_stage_config, load_stage_section, parse_override, stage_section
from fpcell.config.sources import Sources

__all__ = ["Sources", "dump_config", "load_stage_config", "load_stage_section", "parse_override", "stage_section"]
