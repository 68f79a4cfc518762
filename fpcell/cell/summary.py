"""A cell as plain data (for ``fp-info`` and ``--json``) and as readable text."""

import numpy as np

from fpcell.cell.model import Cell, Mechanism
from fpcell.core import se3


def _pose(T: np.ndarray) -> dict:
    return {"xyz_m": (np.round(T[:3, 3], 6) + 0.0).tolist(),
            "rpy_deg": (np.round(np.degrees(se3.rpy_from_R(T[:3, :3])), 6) + 0.0).tolist()}


def _axes(m: Mechanism) -> list[dict]:
    lim = m.limits
    rows = []
    for i, name in enumerate(lim.names):
        rows.append({
            "joint": name,
            "range_deg": "endless" if lim.endless[i] else
            [round(float(np.degrees(lim.lower[i])), 6), round(float(np.degrees(lim.upper[i])), 6)],
            "velocity_deg_s": round(float(np.degrees(lim.velocity[i])), 6),
            "acceleration_deg_s2": round(float(np.degrees(lim.acceleration[i])), 6),
            "jerk_deg_s3": round(float(np.degrees(lim.jerk[i])), 6),
        })
    return rows


def cell_summary(cell: Cell) -> dict:
    """Key facts of a cell as JSON-ready plain data (SI inside, degrees for angles)."""
    return {
        "kind": "cell",
        "name": cell.name,
        "description": cell.description,
        "directory": str(cell.directory),
        "digest": cell.digest,
        "robot": {"model": cell.robot.model, "kinematics": cell.robot.kinematics_type,
                  "urdf": cell.robot.urdf_file.name, "axes": _axes(cell.robot),
                  "collision_shapes": sum(len(s) for s in cell.robot.link_shapes)},
        "positioner": {"model": cell.positioner.model, "urdf": cell.positioner.urdf_file.name,
                       "axes": _axes(cell.positioner),
                       "collision_shapes": sum(len(s) for s in cell.positioner.link_shapes)},
        "placements": {"T_world_robot": _pose(cell.T_world_robot),
                       "T_world_positioner": _pose(cell.T_world_positioner)},
        "tool": {"T_flange_tcp": _pose(cell.tool.T_flange_tcp),
                 "body": [s.name for s in cell.tool.body], "roller": [s.name for s in cell.tool.roller],
                 "lay_down_width_m": cell.tool.lay_down_width},
        "part": {"mesh": cell.part.mesh_file.name, "scale_to_m": cell.part.scale,
                 "T_pflange_part": _pose(cell.part.T_pflange_part)},
        "fixtures": [s.name for s in cell.fixtures],
        "environment": [s.name for s in cell.environment],
        "controller": {"brand": cell.controller.brand, "external_axes": list(cell.controller.external_axes),
                       "j23_coupled": cell.controller.j23_coupled,
                       "mechanical_unit": cell.controller.mechanical_unit},
        "process_file": cell.process_file.name if cell.process_file else None,
        "assumptions": list(cell.assumptions),
    }


def format_cell_summary(s: dict) -> str:
    """Readable multi-line text of ``cell_summary`` output (plus ``checks`` if present)."""
    lines = [f"cell {s['name']}: {s['description']}", f"  digest      {s['digest']}"]
    for role in ("robot", "positioner"):
        r = s[role]
        extra = f", {r['kinematics']} kinematics" if role == "robot" else ""
        lines.append(f"  {role:<11} {r['model']} ({r['urdf']}{extra}, {r['collision_shapes']} collision shapes)")
        for a in r["axes"]:
            rng = a["range_deg"] if a["range_deg"] == "endless" else f"{a['range_deg'][0]:g} … {a['range_deg'][1]:g} deg"
            lines.append(f"    {a['joint']:<10} {rng:<22} v {a['velocity_deg_s']:g} deg/s   "
                         f"a {a['acceleration_deg_s2']:g} deg/s²   j {a['jerk_deg_s3']:g} deg/s³")
    for key in ("T_world_robot", "T_world_positioner"):
        p = s["placements"][key]
        lines.append(f"  {key:<19} xyz {p['xyz_m']} m, rpy {p['rpy_deg']} deg")
    t = s["tool"]
    lines.append(f"  tool        TCP xyz {t['T_flange_tcp']['xyz_m']} m, body {', '.join(t['body'])}; "
                 f"roller {', '.join(t['roller']) or '-'}; lay-down width {t['lay_down_width_m'] * 1e3:g} mm")
    lines.append(f"  part        {s['part']['mesh']} (scale {s['part']['scale_to_m']:g}), "
                 f"at xyz {s['part']['T_pflange_part']['xyz_m']} m on the positioner flange")
    lines.append(f"  fixtures    {', '.join(s['fixtures']) or '-'}")
    lines.append(f"  environment {', '.join(s['environment']) or '-'}")
    c = s["controller"]
    unit = f", unit {c['mechanical_unit']}" if c["mechanical_unit"] else ""
    lines.append(f"  controller  {c['brand']}, positioner on {', '.join(c['external_axes'])}{unit}"
                 f"{', J2/J3 coupled' if c['j23_coupled'] else ''}")
    lines.append(f"  process     {s['process_file'] or '-'}")
    if s["assumptions"]:
        lines.append("  assumptions (figures not published):")
        lines += [f"    {a}" for a in s["assumptions"]]
    for check in s.get("checks", []):
        lines.append(f"  check {'ok  ' if check['ok'] else 'FAIL'} {check['name']}: {check['detail']}")
    return "\n".join(lines)
