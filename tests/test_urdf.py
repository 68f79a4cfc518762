"""URDF adapter: joints, limits, collision shapes, serial chains, and one-line errors."""

import numpy as np
import pytest

from fpcell.cell.urdf import chain_between, load_urdf
from fpcell.core import se3
from fpcell.core.errors import ConfigError
from urdf_fixtures import ROBOTS, write_urdf

SHAPES = """<robot name="shapes">
  <link name="a">
    <collision><origin xyz="0 0 0.1" rpy="0 0 0.5"/><geometry><box size="1 2 3"/></geometry></collision>
    <collision><geometry><cylinder radius="0.1" length="0.5"/></geometry></collision>
  </link>
  <link name="b"><collision><geometry><sphere radius="0.2"/></geometry></collision></link>
  <link name="c"><collision><geometry><mesh filename="meshes/c.stl" scale="0.001 0.001 0.001"/></geometry></collision>
    <collision><geometry><mesh filename="package://pkg/c.dae"/></geometry></collision></link>
  <link name="d"/>
  <joint name="ab" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 -2"/>
    <limit effort="1" velocity="3"/></joint>
  <joint name="bc" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/>
    <limit lower="-0.5" upper="0.5" velocity="0.25" effort="1"/></joint>
  <joint name="ad" type="fixed"><parent link="a"/><child link="d"/></joint>
</robot>
"""


@pytest.fixture()
def shapes_urdf(tmp_path):
    path = tmp_path / "shapes.urdf"
    path.write_text(SHAPES)
    return path


def test_joints_and_limits(shapes_urdf):
    model = load_urdf(shapes_urdf)
    assert model.links == ("a", "b", "c", "d")
    ab, bc, ad = model.joints
    assert (ab.type, ab.parent, ab.child, ab.lower, ab.upper, ab.velocity) == ("continuous", "a", "b", None, None, 3.0)
    np.testing.assert_allclose(ab.axis, [0, 0, -1])
    np.testing.assert_allclose(ab.T_parent_joint, np.eye(4))
    assert (bc.type, bc.lower, bc.upper, bc.velocity) == ("prismatic", -0.5, 0.5, 0.25)
    np.testing.assert_allclose(bc.T_parent_joint, se3.from_xyz_rpy([1, 2, 3], [0.1, 0.2, 0.3]), atol=1e-15)
    np.testing.assert_allclose(bc.axis, [1, 0, 0])  # URDF default
    assert ad.type == "fixed" and ad.velocity is None


def test_collision_shapes(shapes_urdf):
    c = load_urdf(shapes_urdf).collisions
    box, cyl = c["a"]
    assert (box.kind, box.size, cyl.kind, cyl.size) == ("box", (1.0, 2.0, 3.0), "cylinder", (0.1, 0.5))
    np.testing.assert_allclose(box.T_link_shape, se3.from_xyz_rpy([0, 0, 0.1], [0, 0, 0.5]), atol=1e-15)
    np.testing.assert_allclose(cyl.T_link_shape, np.eye(4))
    assert (c["b"][0].kind, c["b"][0].size) == ("sphere", (0.2,))
    mesh, pkg = c["c"]
    assert mesh.kind == "mesh" and mesh.size == (0.001,) * 3 and mesh.mesh == str(shapes_urdf.parent / "meshes/c.stl")
    assert pkg.mesh == "package://pkg/c.dae" and pkg.size == (1.0,) * 3
    assert c["d"] == ()


def test_robot_template_chain(tmp_path):
    model = load_urdf(write_urdf(tmp_path, "kr210_r2700_2"))
    joints = chain_between(model, "base_link", "tool0")
    assert [j.name for j in joints] == [f"joint_a{i}" for i in range(1, 7)] + ["joint_a6-flange", "flange-tool0"]
    np.testing.assert_allclose([j.lower for j in joints[:6]], ROBOTS["kr210_r2700_2"].lower)
    assert [s.kind for s in model.collisions["link_6"]] == ["sphere"]
    assert [j.name for j in chain_between(model, "link_2", "link_4")] == ["joint_a3", "joint_a4"]


def _error(path) -> str:
    with pytest.raises(ConfigError) as e:
        load_urdf(path)
    msg = str(e.value)
    assert msg.startswith(f"{path}: ") and "; " in msg and "\n" not in msg
    return msg


def test_file_errors(tmp_path, shapes_urdf):
    assert "not found" in _error(tmp_path / "missing.urdf")
    broken = tmp_path / "broken.urdf"
    broken.write_text(SHAPES[:300])
    assert "not well-formed" in _error(broken)
    other = tmp_path / "other.urdf"
    other.write_text("<sdf/>")
    assert "not <robot>" in _error(other)
    floating = tmp_path / "floating.urdf"
    floating.write_text(SHAPES.replace('type="fixed"', 'type="floating"'))
    assert "type 'floating'" in _error(floating)
    dangling = tmp_path / "dangling.urdf"
    dangling.write_text(SHAPES.replace('<child link="d"/>', '<child link="e"/>'))
    assert "unknown child link 'e'" in _error(dangling)
    no_name = tmp_path / "no_name.urdf"
    no_name.write_text(SHAPES.replace('<robot name="shapes">', "<robot>"))
    assert "cannot read URDF" in _error(no_name)


def test_chain_errors(shapes_urdf):
    model = load_urdf(shapes_urdf)
    with pytest.raises(ConfigError, match=r"shapes.urdf: unknown link 'x'; links are a, b, c, d"):
        chain_between(model, "a", "x")
    with pytest.raises(ConfigError, match="not below 'b'"):
        chain_between(model, "b", "d")
    assert chain_between(model, "a", "a") == ()
