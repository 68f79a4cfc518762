"""Config loading: defaults, layers, --set overrides, and the errors for bad input."""

import pytest

from fpcell.config import load_stage_config, parse_override
from fpcell.core.errors import ConfigError

DEFAULTS = """
graph:
  step_deg: 1.0
  collision: exact
  branches: [0, 1]
  nested: {margin: 0.1, enabled: true}
plan:
  algorithm: paper
"""


@pytest.fixture()
def defaults(tmp_path):
    p = tmp_path / "default.yaml"
    p.write_text(DEFAULTS)
    return p


def load(defaults, **kw):
    return load_stage_config("graph", defaults_file=defaults, **kw)


def test_defaults_alone(defaults):
    cfg = load(defaults)
    assert cfg == {"step_deg": 1.0, "collision": "exact", "branches": [0, 1],
                   "nested": {"margin": 0.1, "enabled": True}}


def test_layers_and_overrides(defaults, tmp_path):
    cell = tmp_path / "process.yaml"
    cell.write_text("graph: {step_deg: 2}\npath: {anything: 1}\n")
    user = tmp_path / "user.yaml"
    user.write_text("graph: {collision: lazy}\n")
    assert load(defaults, cell_process_file=cell)["step_deg"] == 2.0
    # a --config file replaces the cell's process file as the layer over the defaults
    cfg = load(defaults, config_file=user, cell_process_file=cell)
    assert cfg["step_deg"] == 1.0 and cfg["collision"] == "lazy"
    cfg = load(defaults, overrides=["graph.nested.margin=0.5", "plan.algorithm=exact"])
    assert cfg["nested"] == {"margin": 0.5, "enabled": True}
    assert isinstance(load(defaults, overrides=["graph.step_deg=3"])["step_deg"], float)


@pytest.mark.parametrize("text, message", [
    ("graph: {stepdeg: 2}", "graph.stepdeg: unknown key"),
    ("graph: {step_deg: fast}", "graph.step_deg: expected a number"),
    ("graph: {nested: {enabled: 1}}", "graph.nested.enabled: expected a boolean"),
    ("graph: [1, 2]", "graph: expected a mapping"),
    ("graph: {step_deg: [1", "not valid YAML"),
    ("- 1\n- 2", "expected a mapping of sections"),
])
def test_bad_files_name_file_and_key(defaults, tmp_path, text, message):
    user = tmp_path / "user.yaml"
    user.write_text(text)
    with pytest.raises(ConfigError) as e:
        load(defaults, config_file=user)
    assert message in str(e.value) and str(user) in str(e.value)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("item, message", [
    ("graph.step_deg", "expected section.key=value"),
    ("step_deg=1", "expected section.key=value"),
    ("grpah.step_deg=1", "unknown section 'grpah'"),
    ("graph.nope=1", "graph.nope: unknown key"),
])
def test_bad_overrides(defaults, item, message):
    with pytest.raises(ConfigError, match=message):
        load(defaults, overrides=[item])


def test_parse_override_yaml_scalars():
    assert parse_override("a.b=1.5") == (["a", "b"], 1.5)
    assert parse_override("a.b=true") == (["a", "b"], True)
    assert parse_override("a.b=[1, 2]") == (["a", "b"], [1, 2])
    assert parse_override("a.b.c=exact") == (["a", "b", "c"], "exact")


def test_missing_config_file(defaults, tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load(defaults, config_file=tmp_path / "nope.yaml")


def test_unknown_section_of_shipped_defaults():
    with pytest.raises(ConfigError, match="no section 'nonexistent'"):
        load_stage_config("nonexistent")
