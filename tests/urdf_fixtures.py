"""Test robots: OPW parameter sets (reference/kinematics.md §2) and URDF files written from the
§4g joint templates, with primitive collision geometry on every moving link."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fpcell.cell.urdf import chain_between, load_urdf
from fpcell.kinematics.chain import Chain
from fpcell.kinematics.opw import OPWParams

KUKA_OFFSETS = np.deg2rad([0, -90, 0, 0, 0, 0])
KUKA_SIGNS = (-1, 1, 1, -1, 1, -1)
ABB_OFFSETS = np.deg2rad([0, 0, -90, 0, 0, 0])


@dataclass(frozen=True)
class RobotSpec:
    brand: str  # kuka | abb (selects the URDF template)
    params: OPWParams
    lower_deg: tuple[float, ...]
    upper_deg: tuple[float, ...]
    velocity_deg_s: tuple[float, ...]

    @property
    def lower(self) -> np.ndarray:
        return np.deg2rad(self.lower_deg)

    @property
    def upper(self) -> np.ndarray:
        return np.deg2rad(self.upper_deg)


def _kuka(a1, a2, b, c1, c2, c3, c4):
    return OPWParams(a1, a2, b, c1, c2, c3, c4, KUKA_OFFSETS, KUKA_SIGNS)


def _abb(a1, a2, b, c1, c2, c3, c4):
    return OPWParams(a1, a2, b, c1, c2, c3, c4, ABB_OFFSETS, (1,) * 6)


ROBOTS = {
    "kr210_r2700_2": RobotSpec("kuka", _kuka(0.330, -0.115, 0, 0.645, 1.150, 1.220, 0.215),
                               (-185, -140, -120, -350, -125, -350), (185, -5, 168, 350, 125, 350),
                               (116.79, 111.45, 112, 179, 172, 220)),
    "irb6700_200_260": RobotSpec("abb", _abb(0.320, -0.200, 0, 0.780, 1.125, 1.1425, 0.200),
                                 (-170, -65, -180, -300, -130, -360), (170, 85, 70, 300, 130, 360),
                                 (110, 110, 110, 190, 150, 210)),
    # KR6 R700 sixx limits and speeds are placeholders (not in the reference); tests only need a range
    "kr6_r700_sixx": RobotSpec("kuka", _kuka(0.025, -0.035, 0, 0.400, 0.315, 0.365, 0.080),
                               (-170, -190, -120, -185, -120, -350), (170, 45, 156, 185, 120, 350),
                               (360, 300, 360, 381, 388, 615)),
}
OTHER_PARAMS = {  # for published test vectors only
    "irb2400_10": _abb(0.100, -0.135, 0, 0.615, 0.705, 0.755, 0.085),
    "irb2600_12_165": _abb(0.150, -0.115, 0, 0.445, 0.700, 0.795, 0.085),
    "irb4600_60_205": _abb(0.175, -0.175, 0, 0.495, 0.900, 0.960, 0.135),
}

# (joint name, origin xyz as a function of the OPW geometry, axis) per §4g
_KUKA_JOINTS = [
    ("joint_a1", lambda p: (0, 0, p.c1), (0, 0, -1)),
    ("joint_a2", lambda p: (p.a1, 0, 0), (0, 1, 0)),
    ("joint_a3", lambda p: (p.c2, 0, 0), (0, 1, 0)),
    ("joint_a4", lambda p: (0, 0, -p.a2), (-1, 0, 0)),
    ("joint_a5", lambda p: (p.c3, 0, 0), (0, 1, 0)),
    ("joint_a6", lambda p: (0, 0, 0), (-1, 0, 0)),
]
_ABB_JOINTS = [
    ("joint_1", lambda p: (0, 0, p.c1), (0, 0, 1)),
    ("joint_2", lambda p: (p.a1, 0, 0), (0, 1, 0)),
    ("joint_3", lambda p: (0, 0, p.c2), (0, 1, 0)),
    ("joint_4", lambda p: (0, 0, -p.a2), (1, 0, 0)),
    ("joint_5", lambda p: (p.c3, 0, 0), (0, 1, 0)),
    ("joint_6", lambda p: (p.c4, 0, 0), (1, 0, 0)),
]
_SHAPES = [  # one primitive per link: base_link, link_1 … link_6
    '<box size="0.8 0.8 0.4"/>', '<cylinder radius="0.3" length="0.5"/>', '<box size="1.2 0.3 0.3"/>',
    '<cylinder radius="0.2" length="0.6"/>', '<cylinder radius="0.15" length="1.0"/>',
    '<box size="0.2 0.2 0.2"/>', '<sphere radius="0.1"/>',
]


def _v(x) -> str:
    return " ".join(repr(float(v)) for v in x)


def urdf_text(spec: RobotSpec) -> str:
    """URDF of a robot from the §4g template of its brand: base_link … link_6 → tool0."""
    p = spec.params
    joints = _KUKA_JOINTS if spec.brand == "kuka" else _ABB_JOINTS
    links = ["base_link"] + [f"link_{i}" for i in range(1, 7)]
    out = ['<?xml version="1.0"?>', '<robot name="test_robot">']
    for link, shape in zip(links, _SHAPES):
        out.append(f'  <link name="{link}"><collision><origin xyz="0.1 0 0.05" rpy="0 0.2 0"/>'
                   f'<geometry>{shape}</geometry></collision></link>')
    tail = ["flange", "tool0"] if spec.brand == "kuka" else ["tool0"]
    out += [f'  <link name="{name}"/>' for name in tail]
    for i, (name, xyz, axis) in enumerate(joints):
        lo, hi, v = (float(x) for x in np.deg2rad([spec.lower_deg[i], spec.upper_deg[i], spec.velocity_deg_s[i]]))
        out.append(f'  <joint name="{name}" type="revolute"><parent link="{links[i]}"/><child link="{links[i + 1]}"/>'
                   f'<origin xyz="{_v(xyz(p))}" rpy="0 0 0"/><axis xyz="{_v(axis)}"/>'
                   f'<limit lower="{lo!r}" upper="{hi!r}" velocity="{v!r}" effort="1000"/></joint>')
    half_pi = repr(float(np.pi / 2))
    if spec.brand == "kuka":
        out.append(f'  <joint name="joint_a6-flange" type="fixed"><parent link="link_6"/><child link="flange"/>'
                   f'<origin xyz="{_v((p.c4, 0, 0))}" rpy="0 0 0"/></joint>')
        out.append(f'  <joint name="flange-tool0" type="fixed"><parent link="flange"/><child link="tool0"/>'
                   f'<origin xyz="0 0 0" rpy="0 {half_pi} 0"/></joint>')
    else:
        out.append(f'  <joint name="joint_6-tool0" type="fixed"><parent link="link_6"/><child link="tool0"/>'
                   f'<origin xyz="0 0 0" rpy="0 {half_pi} 0"/></joint>')
    out.append("</robot>")
    return "\n".join(out) + "\n"


def write_urdf(directory: Path, name: str) -> Path:
    """Write the URDF of robot ``name`` (a key of ROBOTS) into ``directory``; return its path."""
    path = Path(directory) / f"{name}.urdf"
    path.write_text(urdf_text(ROBOTS[name]))
    return path


def robot_chain(directory: Path, name: str) -> Chain:
    """Chain base_link → tool0 of robot ``name``, parsed from its written URDF."""
    model = load_urdf(write_urdf(directory, name))
    return Chain.from_urdf_joints(chain_between(model, "base_link", "tool0"))


def random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 6) joint vectors uniform in [−π, π)."""
    return rng.uniform(-np.pi, np.pi, (n, 6))
