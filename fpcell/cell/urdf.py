"""URDF adapter: the only module that imports yourdfpy.

Parses a URDF file into neutral frozen dataclasses (no meshes are loaded) and finds the serial
chain between two links. Lengths in m, angles in rad, speeds in rad/s (m/s for prismatic joints).
Every problem is a ``ConfigError`` with one line ``"<file>: <problem>; <fix>"``.
"""

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yourdfpy

from fpcell.core.errors import ConfigError

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class UrdfJoint:
    """One joint: ``T_parent_joint`` (4, 4) is its origin in the parent link frame, ``axis`` (3,)
    its unit axis in the joint frame; ``lower``/``upper``/``velocity`` are None when absent."""

    name: str
    type: str
    parent: str
    child: str
    T_parent_joint: np.ndarray
    axis: np.ndarray
    lower: float | None
    upper: float | None
    velocity: float | None


@dataclass(frozen=True, eq=False)
class UrdfShape:
    """One <collision> element of a link.

    ``size`` by kind: box (x, y, z) full edge lengths; cylinder (radius, length) about local Z;
    sphere (radius,); mesh (sx, sy, sz) scale of the file's coordinates. ``T_link_shape`` (4, 4)
    places the shape centre in the link frame; ``mesh`` is the mesh file (relative names are
    resolved against the URDF's directory, ``package://`` and other URLs are kept as written).
    """

    kind: str
    size: tuple[float, ...]
    T_link_shape: np.ndarray
    mesh: str | None = None


@dataclass(frozen=True, eq=False)
class UrdfModel:
    """A parsed URDF: its joints and link names in file order, collision shapes per link."""

    source: str
    joints: tuple[UrdfJoint, ...]
    links: tuple[str, ...]
    collisions: dict[str, tuple[UrdfShape, ...]]


def load_urdf(path: str | Path) -> UrdfModel:
    """Parse the URDF file at ``path`` (kinematics and primitive collision data only)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: URDF file not found; check the path (relative to the cell directory)")
    try:
        root = ET.parse(path).getroot()  # strict parse: yourdfpy would silently repair broken XML
    except ET.ParseError as e:
        raise ConfigError(f"{path}: not well-formed XML ({e}); fix the URDF syntax") from None
    if root.tag != "robot":
        raise ConfigError(f"{path}: root element is <{root.tag}>, not <robot>; give a URDF file")
    try:
        robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                                   build_collision_scene_graph=False, load_collision_meshes=False).robot
    except Exception as e:  # yourdfpy reports missing attributes as KeyError/AttributeError/ValueError
        raise ConfigError(f"{path}: cannot read URDF ({type(e).__name__}: {e}); fix the URDF") from None
    links = tuple(link.name for link in robot.links)
    joints = tuple(_joint(path, j, set(links)) for j in robot.joints)
    children = [j.child for j in joints]
    for name in set(children):
        if children.count(name) > 1:
            raise ConfigError(f"{path}: link '{name}' is the child of several joints; a URDF must be a tree")
    collisions = {link.name: tuple(_shape(path, c) for c in link.collisions) for link in robot.links}
    return UrdfModel(str(path), joints, links, collisions)


def chain_between(model: UrdfModel, base_link: str, tip_link: str) -> tuple[UrdfJoint, ...]:
    """Joints on the path from ``base_link`` down to ``tip_link``, in order (fixed joints included)."""
    for link in (base_link, tip_link):
        if link not in model.links:
            raise ConfigError(f"{model.source}: unknown link '{link}'; links are {', '.join(model.links)}")
    by_child = {j.child: j for j in model.joints}
    path = []
    link = tip_link
    while link != base_link:
        if link not in by_child:
            raise ConfigError(f"{model.source}: link '{tip_link}' is not below '{base_link}', so they do not "
                              f"bound a serial chain; choose a base link that is an ancestor of the tip link")
        path.append(by_child[link])
        link = by_child[link].parent
    return tuple(reversed(path))


def _joint(path: Path, j, links: set[str]) -> UrdfJoint:
    if j.type not in JOINT_TYPES:
        raise ConfigError(f"{path}: joint '{j.name}' has type '{j.type}'; use one of {', '.join(JOINT_TYPES)}")
    for role, link in (("parent", j.parent), ("child", j.child)):
        if link not in links:
            raise ConfigError(f"{path}: joint '{j.name}' names unknown {role} link '{link}'; "
                              f"add the link or fix the name")
    axis = np.asarray(j.axis, dtype=float)  # yourdfpy fills in the URDF default (1, 0, 0)
    norm = np.linalg.norm(axis)
    if not norm > 0.0:
        raise ConfigError(f"{path}: joint '{j.name}' has a zero axis; give a non-zero <axis xyz>")
    lim = j.limit
    lower = None if lim is None or lim.lower is None else float(lim.lower)
    upper = None if lim is None or lim.upper is None else float(lim.upper)
    velocity = None if lim is None or lim.velocity is None else float(lim.velocity)
    if j.type == "continuous":
        lower = upper = None
    T = np.eye(4) if j.origin is None else j.origin
    return UrdfJoint(j.name, j.type, j.parent, j.child, _frozen(T), _frozen(axis / norm),
                     lower, upper, velocity)


def _shape(path: Path, c) -> UrdfShape:
    g = c.geometry
    T = _frozen(np.eye(4) if c.origin is None else c.origin)
    if g.box is not None:
        return UrdfShape("box", tuple(float(v) for v in g.box.size), T)
    if g.cylinder is not None:
        return UrdfShape("cylinder", (float(g.cylinder.radius), float(g.cylinder.length)), T)
    if g.sphere is not None:
        return UrdfShape("sphere", (float(g.sphere.radius),), T)
    scale = np.broadcast_to(np.asarray(1.0 if g.mesh.scale is None else g.mesh.scale, dtype=float), (3,))
    name = g.mesh.filename
    if "://" not in name and not Path(name).is_absolute():
        name = str(path.parent / name)
    return UrdfShape("mesh", tuple(float(v) for v in scale), T, name)
