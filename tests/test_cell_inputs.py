"""Inputs that belong together (issue 16): cell.yaml keys spelt wrong, cell.yaml axes that disagree
with their URDF joints, a hoop ply on a part without a cylindrical section, and artefacts of a
user cell that later stages open from any directory — each refused in one line naming the file,
the field and the fix."""

import shutil
from pathlib import Path

import pytest
import yaml

from fpcell.cell.model import CELLS_DIR, load_cell
from fpcell.core.errors import ConfigError


def _cell_copy(tmp_path: Path, name: str, edit) -> Path:
    """A copy of reference cell ``name`` in tmp_path/c with ``edit(data)`` applied to its cell.yaml."""
    d = tmp_path / "c"
    shutil.copytree(CELLS_DIR / name, d)
    data = yaml.safe_load((d / "cell.yaml").read_text())
    edit(data)
    (d / "cell.yaml").write_text(yaml.safe_dump(data))
    return d


def _refused(d: Path) -> str:
    with pytest.raises(ConfigError) as e:
        load_cell(d)
    text = str(e.value)
    assert "\n" not in text and text.startswith(f"{d / 'cell.yaml'}:"), text
    return text


def _rename(mapping: dict, old: str, new: str) -> None:
    mapping[new] = mapping.pop(old)


# --- misspelt keys -----------------------------------------------------------------------------

@pytest.mark.parametrize("edit, message", [
    (lambda d: _rename(d, "robot", "robtot"), "cell.yaml:robtot: unknown key; did you mean 'robot'?"),
    (lambda d: _rename(d["robot"]["joints"][1], "velocity_deg_s", "velocty_deg_s"),
     "cell.yaml:robot.joints[1].velocty_deg_s: unknown key; did you mean 'velocity_deg_s'?"),
    (lambda d: d["controller"].update(mechanical_unt="STN1"),  # an optional key: found when the mapping is done
     "cell.yaml:controller.mechanical_unt: unknown key; did you mean 'mechanical_unit'?"),
    (lambda d: _rename(d["robot"]["joints"][1], "lower_deg", "lower"),  # too far from lower_deg to guess
     "cell.yaml:robot.joints[1].lower_deg: missing (required)"),
])
def test_misspelt_cell_key_is_named_with_the_closest(tmp_path, edit, message):
    assert _refused(_cell_copy(tmp_path, "kr210-liner", edit)).endswith(message)


def test_missing_key_is_not_taken_for_a_later_one(tmp_path):
    """upper_deg, read after lower_deg, is not a misspelt lower_deg."""
    d = _cell_copy(tmp_path, "kr210-liner", lambda d: d["robot"]["joints"][0].pop("lower_deg"))
    assert _refused(d).endswith("robot.joints[0].lower_deg: missing (required)")
