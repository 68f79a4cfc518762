"""A starter cell around a generated robot (``fp-cell new``): cell.yaml, robot.urdf, a 1-axis
turntable (positioner.urdf) and a placeholder part (part.stl, a 0.6 × 0.4 × 0.02 m plate), which
loads and passes ``fp-info --check`` as written. The author then replaces the positioner, part,
tool and placements (docs/cell-format.md, "Writing a new cell")."""

import io
import math

import numpy as np
import trimesh

from fpcell.cell.opw_urdf import OpwRobotSpec, urdf_text

TURNTABLE_HEIGHT = 0.75   # m: faceplate above the floor
TURNTABLE_SPEEDS = (90.0, 180.0, 1800.0)  # deg/s, deg/s², deg/s³ (assumed, as in the reference cells)
PLATE_M = (0.6, 0.4, 0.02)  # placeholder part: a plate lying on the faceplate


def reach(spec: OpwRobotSpec) -> float:
    """Largest distance (m) of the wrist centre from axis 1: |a1| + c2 + √(a2² + c3²)."""
    p = spec.params
    return abs(p.a1) + p.c2 + math.hypot(p.a2, p.c3)


def cell_files(spec: OpwRobotSpec, name: str, brand: str) -> dict[str, bytes]:
    """The files of a starter cell ``name`` for a ``brand`` (abb | kuka) controller: file name →
    content. The turntable stands at 0.55 × reach in front of the robot (+x)."""
    return {
        "cell.yaml": cell_yaml(spec, name, brand).encode(),
        "robot.urdf": urdf_text(spec).encode(),
        "positioner.urdf": TURNTABLE_URDF.encode(),
        "part.stl": _plate_stl(),
    }


def cell_yaml(spec: OpwRobotSpec, name: str, brand: str) -> str:
    """cell.yaml text of the starter cell (the robot section filled in from ``spec``)."""
    p = spec.params
    v, a, j = TURNTABLE_SPEEDS
    joints = "\n".join(_joint_line(jt) for jt in spec.joints)
    external = "[E1]" if brand == "kuka" else "[eax_a]\n  mechanical_unit: STN1"
    return f"""\
# Starter cell written by fp-cell new: replace the positioner, part, tool and placements with your
# cell's (docs/cell-format.md, "Writing a new cell"), then run fp-info {name} --check.
schema: fpcell.cell/1
name: {_quote(name)}
description: {_quote(spec.model + " with a placeholder turntable and plate (starter cell)")}

robot:
  model: {_quote(spec.model)}
  urdf: robot.urdf                   # written by fp-cell new from the parameters below
  base_link: base_link
  flange_link: tool0                 # z out of the flange (= OPW end frame)
  kinematics:
    type: opw
    a1_m: {p.a1!r}
    a2_m: {p.a2!r}
    b_m: {p.b!r}
    c1_m: {p.c1!r}
    c2_m: {p.c2!r}
    c3_m: {p.c3!r}
    c4_m: {p.c4!r}
    offsets_deg: {_list(np.degrees(p.offsets))}
    sign_corrections: [{", ".join(str(int(v)) for v in p.signs)}]
  joints:
{joints}

positioner:
  model: placeholder 1-axis turntable
  urdf: positioner.urdf
  base_link: base
  flange_link: flange                # faceplate, z up
  axes:
    - {{joint: axis_1, endless: true, velocity_deg_s: {v:g}, acceleration_deg_s2: {a:g}, jerk_deg_s3: {j:g},
       assumption: "placeholder positioner: speeds assumed"}}

placements:
  T_world_robot: {{xyz_m: [0, 0, 0]}}
  T_world_positioner: {{xyz_m: [{round(0.55 * reach(spec), 3):g}, 0, 0]}}

tool:                                # placement head in the tool0 frame (z out of the flange)
  T_flange_tcp: {{xyz_m: [0, 0, 0.40]}}
  body:
    - {{name: head_body, box: {{size_m: [0.30, 0.36, 0.28]}}, pose: {{xyz_m: [0, 0, 0.16]}}}}
    - {{name: head_nose, box: {{size_m: [0.14, 0.16, 0.05]}}, pose: {{xyz_m: [0, 0, 0.325]}}}}
  roller:
    - {{name: roller, cylinder: {{radius_m: 0.04, length_m: 0.10}}, pose: {{xyz_m: [0, 0, 0.36], rpy_deg: [90, 0, 0]}}}}
  lay_down_width_m: 0.0508

part:                                # placeholder plate {PLATE_M[0]:g} × {PLATE_M[1]:g} × {PLATE_M[2]:g} m, bottom centre at the origin
  mesh: part.stl
  units: m
  T_pflange_part: {{xyz_m: [0, 0, 0.001]}}   # 1 mm above the faceplate

fixtures: []

environment:
  - {{name: floor, box: {{size_m: [10, 10, 0.02]}}, pose: {{xyz_m: [0, 0, -0.011]}}}}   # top 1 mm below z = 0

controller:
  brand: {brand}
  robot_joints:                      # controller value = sign·model value + offset, per joint
    sign: [1, 1, 1, 1, 1, 1]
    offset_deg: [0, 0, 0, 0, 0, 0]
  j23_coupled: false
  external_axes: {external}
"""


def _joint_line(j) -> str:
    rng = "endless: true" if j.endless else \
        f"lower_deg: {_num(math.degrees(j.lower))}, upper_deg: {_num(math.degrees(j.upper))}"
    note = f",\n       assumption: {_quote(j.assumption)}" if j.assumption else ""
    return (f"    - {{joint: {j.name}, {rng}, velocity_deg_s: {_num(math.degrees(j.velocity))}, "
            f"acceleration_deg_s2: {_num(math.degrees(j.acceleration))},\n"
            f"       jerk_deg_s3: {_num(math.degrees(j.jerk))}{note}}}")


def _num(x: float) -> str:
    """A degree value as written back: rounded to 1e-9 (undoes the rad round trip)."""
    return repr(round(float(x), 9) + 0.0)


def _list(values) -> str:
    return "[" + ", ".join(_num(v) for v in values) + "]"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _plate_stl() -> bytes:
    mesh = trimesh.creation.box(PLATE_M)
    mesh.apply_translation((0, 0, PLATE_M[2] / 2))
    out = io.BytesIO()
    mesh.export(out, file_type="stl")
    return out.getvalue()


TURNTABLE_URDF = f"""\
<?xml version="1.0"?>
<!-- Placeholder 1-axis turntable written by fp-cell new: pedestal 0.6 x 0.6 m, endless vertical axis, faceplate {TURNTABLE_HEIGHT} m above the floor. Replace it with your positioner. -->
<robot name="turntable">
  <link name="base">
    <collision name="pedestal"><origin xyz="0 0 0.35"/><geometry><box size="0.6 0.6 0.7"/></geometry></collision>
    <visual name="pedestal"><origin xyz="0 0 0.35"/><geometry><box size="0.6 0.6 0.7"/></geometry></visual>
  </link>
  <joint name="axis_1" type="continuous">
    <parent link="base"/>
    <child link="flange"/>
    <origin xyz="0 0 {TURNTABLE_HEIGHT}" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="{math.radians(TURNTABLE_SPEEDS[0])!r}" effort="0"/>
  </joint>
  <link name="flange">
    <collision name="faceplate"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.3" length="0.05"/></geometry></collision>
    <visual name="faceplate"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.3" length="0.05"/></geometry></visual>
  </link>
</robot>
"""
