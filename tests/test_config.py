"""Config loading: defaults < cell process file < --config file < --set, key by key; the source
of every key; --dump-config; and the errors for bad input (files exit 3, --set exit 2)."""

import pytest
import yaml

from fpcell.config import dump_config, load_stage_config, load_stage_section, parse_override
from fpcell.core.errors import ConfigError, UsageError
from fpcell.core.fields import Fields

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


@pytest.fixture()
def layers(defaults, tmp_path):
    """A cell process file and a user file, each giving some keys of graph (and other sections)."""
    cell = tmp_path / "process.yaml"
    cell.write_text("graph: {step_deg: 2, collision: lazy, nested: {margin: 0.2}}\nplan: {algorithm: velocity}\n")
    user = tmp_path / "user.yaml"
    user.write_text("graph: {collision: exact, branches: [5]}\nplan: {algorithm: exact}\n")
    return dict(defaults_file=defaults, cell_process_file=cell, config_file=user)


def test_each_layer_overrides_the_one_below_key_by_key(defaults, layers):
    assert load(defaults, cell_process_file=layers["cell_process_file"]) == {
        "step_deg": 2.0, "collision": "lazy", "branches": [0, 1], "nested": {"margin": 0.2, "enabled": True}}
    # the --config file goes over the cell's process file: its keys win, the others stay
    assert load_stage_config("graph", **layers) == {
        "step_deg": 2.0, "collision": "exact", "branches": [5], "nested": {"margin": 0.2, "enabled": True}}
    # --set goes over both, one key at a time; a list is taken whole
    cfg = load_stage_config("graph", **layers, overrides=["graph.nested.enabled=false", "graph.branches=[1, 2, 3]",
                                                          "plan.algorithm=paper"])
    assert cfg == {"step_deg": 2.0, "collision": "exact", "branches": [1, 2, 3],
                   "nested": {"margin": 0.2, "enabled": False}}
    # a later --set of the same key wins
    assert load(defaults, overrides=["graph.step_deg=3", "graph.step_deg=4"])["step_deg"] == 4.0
    assert isinstance(load(defaults, overrides=["graph.step_deg=3"])["step_deg"], float)


def test_sources_name_the_layer_of_every_key(layers):
    cell, user = str(layers["cell_process_file"]), str(layers["config_file"])
    _, sources = load_stage_section("graph", **layers, overrides=["graph.nested.enabled=false"])
    assert sources.source_of("graph.step_deg") == cell
    assert sources.source_of("graph.collision") == user
    assert sources.source_of("graph.nested.margin") == cell
    assert sources.source_of("graph.nested.enabled") == "--set graph.nested.enabled=false"
    assert sources.source_of("graph.branches[0]") == user  # an item of a list: the layer of the list
    # a mapping: the highest layer that gave one of its keys
    assert sources.source_of("graph.nested") == "--set graph.nested.enabled=false"
    _, sources = load_stage_section("graph", defaults_file=layers["defaults_file"])
    assert sources.source_of("graph.step_deg") == str(layers["defaults_file"])
    assert load_stage_section("plan")[1].source_of("plan.algorithm") == "configs/default.yaml"


def test_typed_config_errors_name_the_layer_of_the_key(layers):
    section, sources = load_stage_section("graph", **layers, overrides=["graph.collision=fast"])
    f = Fields(section, sources, "graph")
    for key, source, error in (("collision", "--set graph.collision=fast: ", UsageError),
                               ("step_deg", f"{layers['cell_process_file']}:", ConfigError),
                               ("branches", f"{layers['config_file']}:", ConfigError)):
        with pytest.raises(error) as e:
            f.fail("bad", key)
        assert str(e.value) == f"{source}graph.{key}: bad"


def test_dump_config_gives_each_source_and_loads_back(layers):
    graph = load_stage_section("graph", **layers, overrides=["graph.nested.enabled=false"])
    plan = load_stage_section("plan", **layers)
    text = dump_config({"graph": graph, "plan": plan})
    assert yaml.safe_load(text) == {"graph": graph[0], "plan": plan[0]}
    lines = {line.split(":")[0].strip(): line for line in text.splitlines()}
    assert lines["step_deg"].endswith(f"# from {layers['cell_process_file']}")
    assert lines["branches"].endswith(f"# from {layers['config_file']}")
    assert lines["enabled"].endswith("# from --set graph.nested.enabled=false")
    assert lines["algorithm"].endswith(f"# from {layers['config_file']}")
    assert lines["nested"] == "  nested:" and lines["graph"] == "graph:"


@pytest.mark.parametrize("text, message", [
    ("graph: {stepdeg: 2}", "graph.stepdeg: unknown key"),
    ("graph: {step_deg: fast}", "graph.step_deg: expected a number"),
    ("graph: {nested: {enabled: 1}}", "graph.nested.enabled: expected a boolean"),
    ("graph: [1, 2]", "graph: expected a mapping"),
    ("graph: {step_deg: [1", "not valid YAML"),
    ("- 1\n- 2", "expected a mapping of sections"),
])
@pytest.mark.parametrize("layer", ["config_file", "cell_process_file"])
def test_bad_files_name_file_and_key(defaults, tmp_path, text, message, layer):
    user = tmp_path / "user.yaml"
    user.write_text(text)
    with pytest.raises(ConfigError) as e:
        load(defaults, **{layer: user})
    assert message in str(e.value) and str(user) in str(e.value)
    assert "\n" not in str(e.value) and not isinstance(e.value, UsageError)


@pytest.mark.parametrize("item, message", [
    ("graph.step_deg", "expected section.key=value, e.g. --set graph.step_deg=2"),
    ("step_deg=1", "expected section.key=value"),
    ("grpah.step_deg=1", "unknown section 'grpah' (known sections: graph, plan)"),
    ("graph.nope=1", "graph.nope: unknown key (known keys: branches, collision, nested, step_deg)"),
    ("graph.step_deg=fast", "graph.step_deg: expected a number (e.g. 1.0), got 'fast'"),
    ("graph.nested=1", "graph.nested: expected a mapping (keys: enabled, margin), got a number"),
    ("plan.nope=1", "plan.nope: unknown key"),  # checked also when the stage does not read the section
    ("plan.algorithm=1", "plan.algorithm: expected a string"),
])
def test_bad_overrides_are_usage_errors(defaults, item, message):
    with pytest.raises(UsageError) as e:
        load(defaults, overrides=[item])
    assert str(e.value).startswith(f"--set {item}: ") and message in str(e.value)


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
