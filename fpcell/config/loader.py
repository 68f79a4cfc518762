"""Load one stage's config section: defaults < the cell's process.yaml < ``--config`` file < ``--set``.

Each layer replaces only the keys it gives (mappings merge key by key, lists are taken whole;
a stage's typed config checks their items). The defaults live in ``configs/default.yaml``
(shipped inside the package as ``fpcell/config/default.yaml``). Every key a layer gives must
exist in the defaults, with a value of the same type; a mistake is reported as
``<layer>: <section.key>: <problem>``, a ConfigError for a file and a UsageError for ``--set``.
Numbers are read as YAML 1.2 reads them (`Loader`: ``1e3`` is 1000, not a string).
"""

import re
from pathlib import Path
from typing import Any

import yaml

from fpcell.config.sources import Sources
from fpcell.core.errors import ConfigError, FpcellError, UsageError
from fpcell.core.fields import did_you_mean

DEFAULTS_PATH = Path(__file__).with_name("default.yaml")
DEFAULTS_NAME = "configs/default.yaml"  # how messages name the shipped defaults


class Loader(yaml.SafeLoader):
    """PyYAML's safe loader, but numbers as YAML 1.2 reads them: ``1e3`` and ``2E-5`` are floats
    (YAML 1.1 wants a dot and a signed exponent, ``1.0e+3``, and reads ``1e3`` as a string)."""


Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def parse(text: str) -> Any:
    """YAML text as data (`Loader`); YAMLError also for nesting too deep to parse."""
    try:
        return yaml.load(text, Loader=Loader)
    except RecursionError:
        raise yaml.YAMLError("nested too deeply") from None


def read_yaml(path: str | Path) -> dict:
    """Parse a YAML file whose top level is a mapping; one-line ConfigError otherwise."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror}); check the path") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ConfigError(f"{path}: not UTF-8 text (byte 0x{raw[e.start]:02x} at offset {e.start}); "
                          "save the config as UTF-8 YAML") from None
    try:
        data = parse(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f": line {mark.line + 1}" if mark else ""
        problem = " ".join(str(getattr(e, "problem", None) or e).split())  # one line
        raise ConfigError(f"{path}{where}: not valid YAML ({problem})") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of sections at the top level, got {type(data).__name__}")
    return data


def parse_override(item: str) -> tuple[list[str], Any]:
    """Split ``section.key=value`` into (["section", "key"], value parsed as a YAML scalar)."""
    key, sep, text = item.partition("=")
    if not sep or not key.strip() or "." not in key:
        raise UsageError(f"--set {item}: expected section.key=value, e.g. --set graph.step_deg=2")
    try:
        value = parse(text) if text.strip() else ""
    except yaml.YAMLError:
        value = text
    return key.strip().split("."), value


def _type_name(value: Any) -> str:
    return {bool: "a boolean", int: "a number", float: "a number", str: "a string",
            list: "a list", dict: "a mapping"}.get(type(value), type(value).__name__)


def yaml_line(value: Any) -> str:
    """A value as one line of YAML."""
    text = yaml.safe_dump(value, default_flow_style=True, width=float("inf"), allow_unicode=True, sort_keys=False)
    return text.removesuffix("\n...\n").strip()


def _merge(base: Any, given: Any, where: str, layer: str, error: type[FpcellError], keys: list[str]) -> Any:
    """Return ``given`` checked against ``base`` (same keys and types), merged into a copy;
    append to ``keys`` the dotted keys it replaces (scalars and whole lists)."""
    if isinstance(base, dict):
        known = ", ".join(sorted(base)) or "none"
        if not isinstance(given, dict):
            raise error(f"{layer}: {where}: expected a mapping (keys: {known}), got {_type_name(given)}")
        out = dict(base)
        for key, value in given.items():
            if key not in base:
                raise error(f"{layer}: {where}.{key}: unknown key (known keys: {known}){did_you_mean(key, base)}")
            out[key] = _merge(base[key], value, f"{where}.{key}", layer, error, keys)
        return out
    keys.append(where)
    if base is None or given is None:  # null replaces or is replaced by anything (the stage's checks follow)
        return given
    numeric = (int, float)
    if isinstance(base, bool) != isinstance(given, bool) or not (
        (isinstance(base, numeric) and isinstance(given, numeric)) or isinstance(given, type(base))
    ):
        raise error(f"{layer}: {where}: expected {_type_name(base)} (e.g. {yaml_line(base)}), got {given!r}")
    return float(given) if isinstance(base, float) and not isinstance(given, bool) else given


def _check_sections(data: dict, defaults: dict, layer: str, error: type[FpcellError]) -> None:
    """Every section of a layer is one of the defaults', with their keys and types."""
    known = ", ".join(sorted(defaults))
    for name, given in data.items():
        if name not in defaults:
            raise error(f"{layer}: unknown section '{name}' (known sections: {known}){did_you_mean(name, defaults)}")
        _merge(defaults[name], given, name, layer, error, [])


def _shown(path: str | Path) -> str:
    """A file as messages name it: relative to the working directory when inside it."""
    try:
        return str(Path(path).absolute().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def load_stage_section(
    section: str,
    config_file: str | Path | None = None,
    cell_process_file: str | Path | None = None,
    overrides: tuple[str, ...] | list[str] = (),
    defaults_file: str | Path = DEFAULTS_PATH,
) -> tuple[dict, Sources]:
    """Effective config of one stage section as plain data, and the layer of each of its keys.

    Every section of each file and every ``--set`` item is checked against the defaults, also
    those of other stages (an unknown section or key is an error, with the closest known name).
    """
    defaults = read_yaml(defaults_file)
    if section not in defaults:
        raise ConfigError(f"{defaults_file}: no section '{section}' (internal: defaults incomplete)")
    effective = defaults[section]
    sources = Sources(DEFAULTS_NAME if Path(defaults_file) == DEFAULTS_PATH else str(defaults_file))

    def apply(given: Any, layer: str, error: type[FpcellError]) -> None:
        nonlocal effective
        keys: list[str] = []
        effective = _merge(effective, given, section, layer, error, keys)
        sources.add(layer, keys)

    for file in (cell_process_file, config_file):
        if file is not None:
            data = read_yaml(file)
            _check_sections({k: v for k, v in data.items() if k != section}, defaults, _shown(file), ConfigError)
            if section in data:
                apply(data[section], _shown(file), ConfigError)
    for item in overrides:
        keys, value = parse_override(item)
        patch: Any = value
        for key in reversed(keys[1:]):
            patch = {key: patch}
        if keys[0] == section:
            apply(patch, f"--set {item}", UsageError)
        else:
            _check_sections({keys[0]: patch}, defaults, f"--set {item}", UsageError)
    return effective, sources


def load_stage_config(section: str, config_file: str | Path | None = None,
                      cell_process_file: str | Path | None = None, overrides: tuple[str, ...] | list[str] = (),
                      defaults_file: str | Path = DEFAULTS_PATH) -> dict:
    """Effective config of one stage section as plain data (``load_stage_section`` without the sources)."""
    return load_stage_section(section, config_file, cell_process_file, overrides, defaults_file)[0]


def stage_section(stage: str, config_file, cell, overrides=()) -> tuple[dict, Sources]:
    """A stage's effective section for a cell (or None) and the layer of each of its keys:
    defaults < the cell's process.yaml < ``config_file`` < ``overrides``."""
    return load_stage_section(stage, config_file, cell.process_file if cell is not None else None, overrides)
