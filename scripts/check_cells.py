"""Quick self-check of the reference cells (independent of the fpcell package).

    python scripts/check_cells.py [CELL ...]      # default: all cells under cells/

Per cell:
  1. URDFs load with yourdfpy (no meshes); joint names, types and <limit> tags equal cell.yaml.
  2. The URDF chain base_link → flange_link composed by hand: equals the OPW / planar-2R forward
     kinematics of the cell.yaml parameters (random joint vectors) and the kinematics.md §3e
     reference tool0 poses (KR 210 R2700-2, IRB 6700-200/2.60).
  3. Collision sanity with oriented bounding boxes (cylinders and the part mesh as their boxes, so
     "clear" is conservative): non-adjacent robot links and the head at HOME, robot at HOME against
     everything else, positioner + fixtures + part against the environment over the axis ranges.
  4. Part mesh: binary STL ≤ 2 MB, watertight, consistently wound, positive volume.
  5. Reach: sample surface points, head normal to the surface (TCP z = −normal), at a few positioner
     angles; is the flange inside the sphere a1 + c2 + √(c3² + a2²) about the axis-2 height, and can
     axes 1–3 put the wrist centre there within their limits (position only, no wrist limits)?
"""

import math
import sys
from pathlib import Path

import numpy as np
import trimesh
import yaml
import yourdfpy

CELLS = Path(__file__).resolve().parents[1] / "cells"
DEG = math.pi / 180

# kinematics.md §3e: controller joints (deg) → tool0 xyz (m), quaternion (x, y, z, w), as printed.
REFERENCE_FK = {
    "KUKA KR 210 R2700-2": [
        ([0, 0, 0, 0, 0, 0], "2.915 0 0.760", "0 0.707107 0 0.707107"),
        ([0, -90, 90, 0, 0, 0], "1.765 0 1.910", "0 0.707107 0 0.707107"),
        ([0, -90, 90, 0, 90, 0], "1.550 0 1.695", "0 1 0 0"),
        ([30, -60, 100, 20, 45, -60], "1.65247 -1.01409 0.73766", "0.612747 0.778656 -0.112546 0.074629"),
    ],
    "ABB IRB 6700-200/2.60": [
        ([0, 0, 0, 0, 0, 0], "1.6625 0 2.105", "0 0.707107 0 0.707107"),
        ([0, 0, 0, 0, 90, 0], "1.4625 0 1.905", "0 1 0 0"),
        ([30, 20, -10, 20, 45, -60], "1.69127 1.03231 1.68029", "-0.607437 0.720831 0.072133 0.325912"),
    ],
}
HOME_DEG = {"kuka": [0, -90, 90, 0, 0, 0], "abb": [0, 0, 0, 0, 0, 0]}
PLANAR_PARK_DEG = [90, -120]   # arm folded away from the turntable


# ------------------------------------------------------------------------------------------ math
def rot(axis, a):
    """Rotation matrix about a unit axis (Rodrigues)."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def rpy_matrix(r, p, y):
    return rot([0, 0, 1], y) @ rot([0, 1, 0], p) @ rot([1, 0, 0], r)


def transform(R=np.eye(3), p=(0, 0, 0)):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def pose(d):
    """cell.yaml pose {xyz_m, rpy_deg} → 4×4."""
    d = d or {}
    return transform(rpy_matrix(*(np.array(d.get("rpy_deg", [0, 0, 0]), float) * DEG)), d.get("xyz_m", [0, 0, 0]))


def printed_tolerance(text):
    """§3e values are exact (≤ 4 decimals) or rounded (5–6 decimals): match exact ones to 1e-6,
    rounded ones to half a unit of their last digit (and never looser than 1e-6)."""
    d = len(text.split(".")[1]) if "." in text else 0
    return 1e-6 if d <= 4 else max(1e-6, 0.5 * 10.0 ** -d + 1e-12)


# ------------------------------------------------------------------------------------------ URDF
class Chain:
    """Serial chain base → tip from a yourdfpy model; fixed links are lumped into their parent."""

    def __init__(self, urdf_path, base, tip):
        self.robot = yourdfpy.URDF.load(str(urdf_path), build_scene_graph=False, load_meshes=False,
                                        build_collision_scene_graph=False, load_collision_meshes=False).robot
        by_child = {j.child: j for j in self.robot.joints}
        path, link = [], tip
        while link != base:
            path.append(by_child[link])
            link = by_child[link].parent
        self.joints = path[::-1]                       # all joints base → tip
        self.moving = [j for j in self.joints if j.type != "fixed"]
        self.links = {l.name: l for l in self.robot.links}
        # chain frame k carries links: base (k = 0), then each moving joint's child + fixed children
        self.groups = [[base]]
        for j in self.joints:
            if j.type != "fixed":
                self.groups.append([])
            self.groups[-1].append(j.child)

    def frames(self, q):
        """World-free link poses {link: T_base_link} for moving-joint values q (rad)."""
        T, out, k = np.eye(4), {self.joints[0].parent: np.eye(4)}, 0
        for j in self.joints:
            T = T @ (np.eye(4) if j.origin is None else j.origin)
            if j.type != "fixed":
                T = T @ transform(rot(j.axis, q[k]))
                k += 1
            out[j.child] = T
        return out

    def fk(self, q):
        return self.frames(q)[self.joints[-1].child]

    def shapes(self, link):
        """(name, T_link_shape, half extents of the bounding box) of a link's collision shapes."""
        out = []
        for c in self.links[link].collisions:
            g, T = c.geometry, (np.eye(4) if c.origin is None else c.origin)
            if g.box is not None:
                h = np.asarray(g.box.size, float) / 2
            elif g.cylinder is not None:
                h = np.array([g.cylinder.radius, g.cylinder.radius, g.cylinder.length / 2])
            else:
                h = np.full(3, g.sphere.radius)
            out.append((f"{link}/{c.name}", T, h))
        return out


def world(T, shapes):
    """Shapes (name, T_link_shape, half extents) of a link at pose T → world boxes."""
    return [(n, T @ Ts, h) for n, Ts, h in shapes]


def cell_shape(s, T_parent):
    """A cell.yaml shape → (name, world T, half extents)."""
    if "box" in s:
        h = np.asarray(s["box"]["size_m"], float) / 2
    elif "cylinder" in s:
        c = s["cylinder"]
        h = np.array([c["radius_m"], c["radius_m"], c["length_m"] / 2])
    else:
        h = np.full(3, s["sphere"]["radius_m"])
    return s["name"], T_parent @ pose(s.get("pose")), h


def gap(A, B):
    """Separating-axis test of two oriented boxes (name, T, half extents): the largest gap along
    the 15 candidate axes (> 0: separated, a lower bound of their distance; ≤ 0: overlapping)."""
    (_, T1, h1), (_, T2, h2) = A, B
    R1, R2, t = T1[:3, :3], T2[:3, :3], T2[:3, 3] - T1[:3, 3]
    axes = [R1[:, i] for i in range(3)] + [R2[:, i] for i in range(3)]
    axes += [np.cross(R1[:, i], R2[:, j]) for i in range(3) for j in range(3)]
    best = -np.inf
    for L in axes:
        n = np.linalg.norm(L)
        if n < 1e-9:
            continue
        L = L / n
        r = np.sum(h1 * np.abs(R1.T @ L)) + np.sum(h2 * np.abs(R2.T @ L))
        best = max(best, abs(t @ L) - r)
    return best


def worst(pairs):
    """(smallest gap, names) over pairs of boxes."""
    g = [(gap(a, b), f"{a[0]} ↔ {b[0]}") for a, b in pairs]
    return min(g) if g else (np.inf, "-")


# ------------------------------------------------------------------------------------------ kinematics
def opw_fk(k, q):
    """OPW forward kinematics (kinematics.md §1), controller joints q (rad) → tool0 4×4."""
    th = np.array(k["sign_corrections"]) * q - np.array(k["offsets_deg"]) * DEG
    a1, a2, b, c1, c2, c3, c4 = (k[n] for n in ("a1_m", "a2_m", "b_m", "c1_m", "c2_m", "c3_m", "c4_m"))
    psi3, kk = math.atan2(a2, c3), math.hypot(a2, c3)
    x = c2 * math.sin(th[1]) + kk * math.sin(th[1] + th[2] + psi3) + a1
    z = c2 * math.cos(th[1]) + kk * math.cos(th[1] + th[2] + psi3) + c1
    wc = rot([0, 0, 1], th[0]) @ np.array([x, b, z])
    R = (rot([0, 0, 1], th[0]) @ rot([0, 1, 0], th[1] + th[2]) @ rot([0, 0, 1], th[3])
         @ rot([0, 1, 0], th[4]) @ rot([0, 0, 1], th[5]))
    return transform(R, wc + c4 * R[:, 2])


def planar_fk(k, q):
    a = q[0] + q[1]
    p = [k["l1_m"] * math.cos(q[0]) + k["l2_m"] * math.cos(a), k["l1_m"] * math.sin(q[0]) + k["l2_m"] * math.sin(a), 0]
    return transform(rot([0, 0, 1], a), p)


def wrist_reachable(k, limits, wc):
    """Can axes 1–3 place the wrist centre wc (robot base frame) within their limits? Position-only
    inverse of the OPW arm (front/back × elbow up/down); returns (ok, distance A2 → wc)."""
    s, o = np.array(k["sign_corrections"]), np.array(k["offsets_deg"]) * DEG
    a1, a2, c1, c2, c3 = (k[n] for n in ("a1_m", "a2_m", "c1_m", "c2_m", "c3_m"))
    psi3, kk = math.atan2(a2, c3), math.hypot(a2, c3)
    rxy, v = math.hypot(wc[0], wc[1]), wc[2] - c1
    d_front = math.hypot(rxy - a1, v)
    ok = False
    for th1, u in ((math.atan2(wc[1], wc[0]), rxy - a1), (math.atan2(wc[1], wc[0]) + math.pi, -rxy - a1)):
        d2 = u * u + v * v
        cos3 = (d2 - c2 * c2 - kk * kk) / (2 * c2 * kk)
        if abs(cos3) > 1:
            continue
        for e in (math.acos(cos3), -math.acos(cos3)):           # e = θ3 + ψ3
            th2 = math.atan2(u, v) - math.atan2(kk * math.sin(e), c2 + kk * math.cos(e))
            th = np.array([th1, th2, e - psi3])
            q = s[:3] * (th + o[:3])
            for q1 in (q[0], q[0] - 2 * math.pi, q[0] + 2 * math.pi):
                qq = np.array([q1, *((q[1:] + math.pi) % (2 * math.pi) - math.pi)])
                if np.all(qq >= limits[:3, 0] - 1e-9) and np.all(qq <= limits[:3, 1] + 1e-9):
                    ok = True
    return ok, d_front


def planar_reachable(k, limits, p):
    """Can the 2R arm put its tip at p (base frame, z ignored) within its joint limits?"""
    l1, l2 = k["l1_m"], k["l2_m"]
    c = (p[0] ** 2 + p[1] ** 2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if abs(c) > 1:
        return False
    for q2 in (math.acos(c), -math.acos(c)):
        q1 = math.atan2(p[1], p[0]) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
        q1 = (q1 + math.pi) % (2 * math.pi) - math.pi
        if limits[0, 0] <= q1 <= limits[0, 1] and limits[1, 0] <= q2 <= limits[1, 1]:
            return True
    return False


# ------------------------------------------------------------------------------------------ samples
def surface_samples(cell_name):
    """(points, outward normals) in the part frame, and positioner sample values (deg)."""
    if cell_name == "kr210-liner":
        pts, nrm = [], []
        for x in (-0.8, -0.6, -0.3, 0.0, 0.3, 0.6, 0.8):
            for phi in np.arange(0, 360, 45) * DEG:
                u = np.array([0, math.cos(phi), math.sin(phi)])
                if abs(x) <= 0.6:
                    p, n = np.array([x, 0, 0]) + 0.3 * u, u
                else:                                              # dome, centre (±0.6, 0, 0)
                    cx = math.copysign(0.6, x)
                    p = np.array([x, 0, 0]) + math.sqrt(0.09 - (x - cx) ** 2) * u
                    n = (p - [cx, 0, 0]) / 0.3
                pts.append(p), nrm.append(n)
        return np.array(pts), np.array(nrm), [[a] for a in (0, 90, 180, 270)]
    if cell_name == "irb6700-mold":
        pts, nrm = [], []
        for x in (-0.55, -0.275, 0.0, 0.275, 0.55):
            for y in (-0.35, 0.0, 0.35):
                pts.append([x, y, 0.15 + x * x / 5.0 - y * y / 4.0])
                n = np.array([-x / 2.5, y / 2.0, 1.0])
                nrm.append(n / np.linalg.norm(n))
        return np.array(pts), np.array(nrm), [[t, r] for t in (-30, 0, 30) for r in (0, 90, 180, 270)]
    # planar-2r: side wall at mid-height
    t = np.arange(0, 360, 30) * DEG
    pts = np.stack([0.3 * np.cos(t), 0.2 * np.sin(t), np.full(len(t), 0.025)], axis=1)
    n = np.stack([np.cos(t) / 0.3, np.sin(t) / 0.2, 0 * t], axis=1)
    return pts, n / np.linalg.norm(n, axis=1, keepdims=True), [[a] for a in range(0, 360, 45)]


# ------------------------------------------------------------------------------------------ the check
def check(cell_dir: Path) -> bool:
    cfg = yaml.safe_load((cell_dir / "cell.yaml").read_text())
    name, rob, pos = cfg["name"], cfg["robot"], cfg["positioner"]
    kin, brand = rob["kinematics"], cfg["controller"]["brand"]
    ok = True

    def report(good, text):
        nonlocal ok
        ok = ok and good
        print(f"  [{'ok' if good else 'FAIL'}] {text}")

    print(f"{name}: {cfg['description']}")
    robot = Chain(cell_dir / rob["urdf"], rob["base_link"], rob["flange_link"])
    posi = Chain(cell_dir / pos["urdf"], pos["base_link"], pos["flange_link"])

    # 1. limits: URDF <limit> = cell.yaml (rad, rad/s)
    bad = []
    for chain, items in ((robot, rob["joints"]), (posi, pos["axes"])):
        names = [j.name for j in chain.moving]
        if names != [i["joint"] for i in items]:
            bad.append(f"joint order {names}")
            continue
        for j, i in zip(chain.moving, items):
            if i.get("endless"):
                good = j.type == "continuous"
            else:
                good = (j.type == "revolute" and abs(j.limit.lower - i["lower_deg"] * DEG) < 1e-12
                        and abs(j.limit.upper - i["upper_deg"] * DEG) < 1e-12)
            good = good and abs(j.limit.velocity - i["velocity_deg_s"] * DEG) < 1e-12
            if not good:
                bad.append(j.name)
    report(not bad, "URDF joints and <limit> tags equal cell.yaml" + (f" (mismatch: {bad})" if bad else ""))
    limits = np.array([[i["lower_deg"] * DEG, i["upper_deg"] * DEG] for i in rob["joints"]])

    # 2. forward kinematics: URDF chain vs analytic model and §3e
    rng = np.random.default_rng(0)
    fk = opw_fk if kin["type"] == "opw" else planar_fk
    err = max(np.abs(robot.fk(q) - fk(kin, q)).max()
              for q in rng.uniform(limits[:, 0], limits[:, 1], (200, len(limits))))
    report(err < 1e-9, f"URDF chain = {kin['type']} FK of the cell.yaml parameters, 200 random q: max error {err:.1e}")
    for q_deg, xyz, quat in REFERENCE_FK.get(rob["model"], []):
        T = robot.fk(np.array(q_deg) * DEG)
        ref = np.array((xyz + " " + quat).split(), float)
        tol = np.array([printed_tolerance(v) for v in (xyz + " " + quat).split()])
        w, x, y, z = trimesh.transformations.quaternion_from_matrix(T)
        qt = np.array([x, y, z, w]) * (1 if np.dot([x, y, z, w], ref[3:]) >= 0 else -1)
        err = np.abs(np.concatenate([T[:3, 3], qt]) - ref)
        report(np.all(err <= tol), f"§3e q = {q_deg}: tool0 {np.round(T[:3, 3], 6).tolist()} m; max |Δ| position "
                                   f"{err[:3].max():.1e} m, quaternion {err[3:].max():.1e} (tol {tol.max():.0e})")

    # 3. collisions (conservative boxes)
    T_w_r, T_w_p = pose(cfg["placements"]["T_world_robot"]), pose(cfg["placements"]["T_world_positioner"])
    home = np.array(HOME_DEG[brand] if kin["type"] == "opw" else PLANAR_PARK_DEG) * DEG
    fr = robot.frames(home)
    robot_boxes = [[b for link in g for b in world(T_w_r @ fr[link], robot.shapes(link))] for g in robot.groups]
    T_w_flange = T_w_r @ fr[rob["flange_link"]]
    tool = [cell_shape(s, T_w_flange) for s in cfg["tool"]["body"] + cfg["tool"]["roller"]]
    pairs = [(a, b) for i in range(len(robot_boxes)) for j in range(i + 2, len(robot_boxes))
             for a in robot_boxes[i] for b in robot_boxes[j]]
    g, who = worst(pairs)
    label = "HOME" if kin["type"] == "opw" else "park"
    report(g > 0, f"{label} {np.round(home / DEG).astype(int).tolist()}: non-adjacent robot links clear by ≥ {g:.3f} m ({who})")
    g, who = worst([(t, b) for t in tool for boxes in robot_boxes[:-1] for b in boxes])
    report(g > 0, f"{label}: head clear of the robot links below the last one by ≥ {g:.3f} m ({who})")

    mesh = trimesh.load(cell_dir / cfg["part"]["mesh"])
    T_pf_part = pose(cfg["part"]["T_pflange_part"])
    lo, hi = mesh.bounds
    env = [cell_shape(s, np.eye(4)) for s in cfg["environment"]]

    def positioner_boxes(qp):
        f = posi.frames(np.array(qp) * DEG)
        links = [b for g in posi.groups for link in g for b in world(T_w_p @ f[link], posi.shapes(link))]
        T_flange = T_w_p @ f[pos["flange_link"]]
        carried = [cell_shape(s, T_flange) for s in cfg.get("fixtures", [])]
        carried.append(("part", T_flange @ T_pf_part @ transform(p=(lo + hi) / 2), (hi - lo) / 2))
        return links, carried

    pos_links, carried = positioner_boxes([0] * len(posi.moving))
    everything = [b for boxes in robot_boxes for b in boxes] + tool
    g, who = worst([(a, b) for a in everything for b in pos_links + carried + env
                    if not (a[0].startswith(robot.groups[0][0] + "/") and b[0] == "floor")])
    report(g > 0, f"{label}: robot + head clear of positioner, fixtures, part and environment by ≥ {g:.3f} m ({who})")

    # positioner over its range against the environment (and its own non-adjacent links)
    axes = pos["axes"]
    grids = [np.arange(0, 360, 30) if a.get("endless") else np.linspace(a["lower_deg"], a["upper_deg"], 5) for a in axes]
    qs = np.array(np.meshgrid(*grids, indexing="ij")).reshape(len(axes), -1).T
    g_min, who_min = np.inf, "-"
    for qp in qs:
        links, carried = positioner_boxes(qp)
        by_group = [[b for b in links if b[0].split("/")[0] in g] for g in posi.groups]
        pairs = [(a, b) for a in [b for b in links if b[0].split("/")[0] != pos["base_link"]] + carried for b in env]
        pairs += [(a, b) for a in carried for g in by_group[:-1] for b in g]          # part/fixtures vs positioner
        pairs += [(a, b) for i in range(len(by_group)) for j in range(i + 2, len(by_group))
                  for a in by_group[i] for b in by_group[j]]                        # non-adjacent positioner links
        g, who = worst(pairs)
        if g < g_min:
            g_min, who_min = g, f"{who} at {qp.tolist()}°"
    report(g_min > 0, f"positioner over {len(qs)} axis samples: moving links, fixtures and part clear of the "
                      f"environment and of the positioner itself by ≥ {g_min:.3f} m ({who_min})")

    # 4. part mesh
    size = (cell_dir / cfg["part"]["mesh"]).stat().st_size
    binary = not (cell_dir / cfg["part"]["mesh"]).read_bytes()[:5].lower().startswith(b"solid")
    report(binary and size <= 2_000_000 and mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0,
           f"part {cfg['part']['mesh']}: {len(mesh.faces)} triangles, {size} bytes, binary {binary}, watertight "
           f"{mesh.is_watertight}, winding consistent {mesh.is_winding_consistent}, volume {mesh.volume:.4f} m³")

    # 5. reach
    pts, nrm, pos_samples = surface_samples(name)
    T_fl_tcp = pose(cfg["tool"]["T_flange_tcp"])
    T_r_w = np.linalg.inv(T_w_r)
    reach_any = np.zeros(len(pts), bool)
    print(f"  reach (head normal to the surface; 'presented' = normal within 120° of the horizontal"
          f" direction to the robot and not steeply down):")
    for qp in pos_samples:
        T_w_pf = T_w_p @ posi.fk(np.array(qp) * DEG)
        n_pres = n_reach = n_sphere = 0
        dists = []
        for i, (p, n) in enumerate(zip(pts, nrm)):
            pw = (T_w_pf @ T_pf_part @ [*p, 1])[:3]
            nw = (T_w_pf @ T_pf_part)[:3, :3] @ n
            z = -nw
            x = np.cross([0, 0, 1], z) if abs(z[2]) < 0.9 else np.cross([0, 1, 0], z)
            x /= np.linalg.norm(x)
            T_w_tcp = transform(np.stack([x, np.cross(z, x), z], axis=1), pw)
            T_r_fl = T_r_w @ T_w_tcp @ np.linalg.inv(T_fl_tcp)
            if kin["type"] == "opw":
                n_r = T_r_w[:3, :3] @ nw
                h = -T_r_fl[:3, 3] * [1, 1, 0]                 # horizontal direction to axis 1
                presented = n_r @ (h / np.linalg.norm(h)) > -0.5 and n_r[2] > -0.5
                wc = T_r_fl[:3, 3] - kin["c4_m"] * T_r_fl[:3, 2]
                sphere = np.linalg.norm(T_r_fl[:3, 3] - [0, 0, kin["c1_m"]]) <= (
                    kin["a1_m"] + kin["c2_m"] + math.hypot(kin["c3_m"], kin["a2_m"]))
                good, d = wrist_reachable(kin, limits, wc)
                if presented:
                    dists.append(d)
            else:
                pr = T_r_fl[:3, 3]
                n_r = T_r_w[:3, :3] @ nw
                presented = n_r @ (-pr / np.linalg.norm(pr)) > 0
                sphere = np.hypot(pr[0], pr[1]) <= kin["l1_m"] + kin["l2_m"]
                good = planar_reachable(kin, limits, pr)
                if presented:
                    dists.append(float(np.hypot(pr[0], pr[1])))
            if presented:
                n_pres += 1
                n_sphere += bool(sphere)
                n_reach += bool(good)
                reach_any[i] |= bool(good)
        span = f", wrist/tip distance {min(dists):.2f} … {max(dists):.2f} m" if dists else ""
        print(f"    positioner {qp}°: {n_pres}/{len(pts)} presented; of those {n_sphere} in the reach sphere, "
              f"{n_reach} reachable by axes 1–{3 if kin['type'] == 'opw' else 2} within limits{span}")
    report(reach_any.all(), f"every sample point ({len(pts)}) is presented and reachable at some positioner sample"
                            + ("" if reach_any.all() else f" (not: {np.round(pts[~reach_any], 3).tolist()})"))
    return ok


def main(argv):
    names = argv or sorted(d.name for d in CELLS.iterdir() if (d / "cell.yaml").is_file())
    results = [check(CELLS / n) for n in names]
    print("all checks passed" if all(results) else "SOME CHECKS FAILED")
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
