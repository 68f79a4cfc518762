"""A robot URDF from OPW parameters and joint limits (docs/cell-format.md, "Writing a new cell").

The joint origins reproduce the OPW forward kinematics (fpcell.kinematics.opw) exactly: joint i
turns by θi = s_i·q_i − o_i about its OPW axis, so the URDF joint value q_i is the OPW model value.
Frames follow the ROS-Industrial form: every link frame is parallel to the base at q = 0 (all
origins rpy 0), the joint axes carry the signs and offsets, and ``tool0`` (z out of the flange =
the OPW end frame) sits on the flange face of ``link_6``.

Each link carries one primitive collision envelope sized from the OPW lengths. Links next to each
other either always overlap or never meet (each joint turns a shape that is round about it, or
turns two shapes that share a point on its axis), and links two joints apart never meet inside the
joint ranges:

* base vs upper arm: the pedestal top stays below the lowest point the upper arm reaches inside
  the range of joint 2 (computed; the upper arm is a box);
* shoulder vs elbow: both inside discs about axes 2 and 3 whose radii add up to less than c2;
* upper arm vs forearm: the upper arm lies beside the arm plane (+y), the forearm tube in it;
* elbow vs wrist: both inside discs about axis 3 and the wrist centre, closer than √(a2² + c3²);
* forearm vs flange: the tube ends further from the wrist centre than any point of the flange disc.

Lengths in m, angles in rad; arrays (3,) are vectors, (4, 4) transforms.
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fpcell.core import se3
from fpcell.core.errors import ConfigError
from fpcell.core.fields import Fields
from fpcell.kinematics.opw import OPWParams

JERK_PER_S = 10.0  # jerk default: 10 × acceleration per second (what the reference cells assume)
CLEAR = 0.01       # m: clearance kept between envelopes that must never meet
UPPER_ARM = 0.16   # upper-arm box half width / c2
FOREARM = 0.12     # forearm tube radius / c3
SHOULDER = 1.25    # shoulder box half width / upper-arm half width
ELBOW = 1.2        # elbow cylinder radius / upper-arm half width
WRIST = (0.85, 2.2)   # wrist cylinder radius and length / forearm radius
FLANGE = (0.5, 0.35)  # flange disc radius and thickness / c4
PEDESTAL = 0.8     # largest pedestal radius / shoulder footprint (|a1| + shoulder half width)
PEDESTAL_MIN = 0.25  # smallest pedestal height / c1 (a narrower pedestal is taken first)

LINKS = ("base_link",) + tuple(f"link_{i}" for i in range(1, 7))
OPW_AXES = np.eye(3)[[2, 1, 1, 2, 1, 2]]  # joint axes z y y z y z in the OPW frames (upright zero pose)


@dataclass(frozen=True)
class JointSpec:
    """One robot joint: range ``lower``/``upper`` (rad, ±inf when ``endless``), ``velocity``
    (rad/s), ``acceleration`` (rad/s²), ``jerk`` (rad/s³); ``assumption`` is the cell.yaml note."""

    name: str
    lower: float
    upper: float
    velocity: float
    acceleration: float
    jerk: float
    endless: bool = False
    assumption: str | None = None


@dataclass(frozen=True)
class OpwRobotSpec:
    """What the generator needs: the robot's model name, OPW parameters and its 6 joints."""

    model: str
    params: OPWParams
    joints: tuple[JointSpec, ...]


@dataclass(frozen=True)
class Envelope:
    """A collision primitive of link ``link`` (0 = base_link … 6 = link_6): ``kind`` box (size =
    x, y, z edge lengths) or cylinder (size = radius, length about local z); ``T_opw`` (4, 4)
    places its centre in the link's OPW frame (the frame of the upright OPW zero pose)."""

    link: int
    name: str
    kind: str
    size: tuple[float, ...]
    T_opw: np.ndarray


def read_robot_spec(f: Fields) -> OpwRobotSpec:
    """An OPW robot from a mapping with the keys of cell.yaml's ``robot`` section: ``model``,
    ``kinematics`` (type opw, a1_m … c4_m, offsets_deg, sign_corrections) and ``joints`` (6 entries:
    optional ``joint`` name, lower_deg/upper_deg or endless, velocity_deg_s, acceleration_deg_s2,
    optional jerk_deg_s3, default JERK_PER_S × acceleration). A cell.yaml's ``urdf``,
    ``base_link`` and ``flange_link`` are ignored: the generator writes its own."""
    for key in ("urdf", "base_link", "flange_link"):
        f.raw(key, None)
    k = f.sub("kinematics")
    k.string("type", choices=("opw",))
    signs = k.vector("sign_corrections", 6, [1.0] * 6)
    if not np.all(np.abs(signs) == 1):
        k.fail(f"expected +1 or -1 per joint, got {signs.tolist()}", "sign_corrections")
    params = OPWParams(*(k.number(f"{n}_m") for n in ("a1", "a2", "b")),
                       *(k.number(f"{n}_m", positive=True) for n in ("c1", "c2", "c3", "c4")),
                       offsets=tuple(np.radians(k.vector("offsets_deg", 6, [0.0] * 6))), signs=tuple(signs))
    k.done()
    entries = f.items("joints")
    if len(entries) != 6:
        f.fail(f"expected 6 entries (one per joint, base to flange), got {len(entries)}", "joints")
    joints = tuple(_joint(e, i) for i, e in enumerate(entries))
    names = [j.name for j in joints]
    if len(set(names)) != 6:
        f.fail(f"joint names must differ, got {names}", "joints")
    spec = OpwRobotSpec(f.string("model"), params, joints)
    f.done()
    return spec


def _joint(e: Fields, i: int) -> JointSpec:
    name = e.string("joint", f"joint_{i + 1}")
    endless = e.boolean("endless", False)
    if endless:
        if e.has("lower_deg") or e.has("upper_deg"):
            e.fail("an endless joint has no lower_deg/upper_deg; remove them or endless: true")
        lo, hi = -math.inf, math.inf
    else:
        lo, hi = math.radians(e.number("lower_deg")), math.radians(e.number("upper_deg"))
        if not lo < hi:
            e.fail(f"expected lower_deg < upper_deg, got {math.degrees(lo):g} and {math.degrees(hi):g}")
    acc = e.number("acceleration_deg_s2", positive=True)
    note = e.raw("assumption", None)
    if e.has("jerk_deg_s3"):
        jerk = e.number("jerk_deg_s3", positive=True)
    else:
        jerk = JERK_PER_S * acc
        note = "; ".join(n for n in (note, f"jerk not published: {JERK_PER_S:g} × acceleration per second") if n)
    joint = JointSpec(name, lo, hi, math.radians(e.number("velocity_deg_s", positive=True)), math.radians(acc),
                      math.radians(jerk), endless, note)
    e.done()
    return joint


def zero_rotations(params: OPWParams) -> np.ndarray:
    """D (7, 3, 3): orientation of OPW frame k (0 = base … 6 = flange) at q = 0, in the base frame
    (the offsets turn each frame about its joint axis: θ = −o at q = 0)."""
    D = [np.eye(3)]
    for axis, o in zip(OPW_AXES, params.offsets):
        D.append(D[-1] @ se3.rot_axis(axis, -o))
    return np.array(D)


def joint_origins(params: OPWParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """URDF joints of the OPW chain: origins xyz (6, 3) in the parent link frame, axes (6, 3)
    (sign corrections included) and the tool0 rotation (3, 3) in the link_6 frame.

    In OPW frames joint i sits at d_i (a1 and b to axis 2, c2 to axis 3, a2 across to axis 4,
    c3 along it to the wrist centre, c4 to the flange face); in link frames parallel to the base
    at q = 0 that is D_(i−1)·d_i, the axis s_i·D_(i−1)·u_i, and tool0 is turned by D_6."""
    p = params
    d = np.array([[0, 0, p.c1], [p.a1, p.b, 0], [0, 0, p.c2], [p.a2, 0, 0], [0, 0, p.c3], [0, 0, p.c4]], float)
    D = zero_rotations(p)
    xyz = np.einsum("kij,kj->ki", D[:6], d)
    axes = np.array(p.signs)[:, None] * np.einsum("kij,kj->ki", D[:6], OPW_AXES)
    return _snap(xyz), _snap(axes), _snap(D[6])


def envelopes(spec: OpwRobotSpec) -> list[Envelope]:
    """One collision primitive per link, sized from the OPW lengths (module docstring); ConfigError
    when the geometry leaves no room for them (e.g. joint 2's range lets the upper arm reach the
    floor next to the pedestal)."""
    p = spec.params
    u = UPPER_ARM * p.c2                       # upper-arm half width
    r4 = FOREARM * p.c3                        # forearm tube radius
    w1 = SHOULDER * u                          # shoulder half width
    R3 = ELBOW * u                             # elbow radius about axis 3
    r5, L5 = WRIST[0] * r4, WRIST[1] * r4      # wrist cylinder about axis 5
    r6, t6 = FLANGE[0] * p.c4, FLANGE[1] * p.c4  # flange disc
    y_arm = r4 + 2 * CLEAR                     # upper arm from y_arm to y_arm + 2u, beside the arm plane
    tube_end = p.c3 - math.hypot(p.c4, r6) - CLEAR  # tube from the elbow to here along axis 4
    where = f"{spec.model}: OPW geometry"
    if tube_end < 2 * r4:
        raise ConfigError(f"{where}: c3 = {p.c3:g} m leaves no forearm between the elbow and the flange "
                          f"(c4 = {p.c4:g} m); check c3 and c4")
    if R3 + math.hypot(r5, L5 / 2) > math.hypot(p.a2, p.c3) - CLEAR:
        raise ConfigError(f"{where}: the wrist centre is too close to axis 3 for an elbow and a wrist body; "
                          "check a2 and c3")
    reach1 = p.c2 - R3 - CLEAR                 # shoulder inside this distance of axis 2 (xz)
    dx = abs(p.a1) + w1
    if dx ** 2 + w1 ** 2 > reach1 ** 2:
        raise ConfigError(f"{where}: a1 = {p.a1:g} m is too long for c2 = {p.c2:g} m to fit a shoulder that "
                          "clears the elbow; check a1 and c2")
    j2 = spec.joints[1]
    theta2 = np.sort(p.signs[1] * np.array([j2.lower, j2.upper]) - p.offsets[1]) if not j2.endless \
        else np.array([-math.pi, math.pi])
    for r0 in PEDESTAL * dx * np.linspace(1.0, 0.25, 16):  # the widest pedestal PEDESTAL_MIN × c1 tall
        lowest = _lowest_in_slab(p.a1, p.c1, u, p.c2, r0, theta2)
        top = min(p.c1 / 2, lowest - CLEAR)    # pedestal top
        if top >= PEDESTAL_MIN * p.c1:
            break
    else:
        raise ConfigError(f"{where}: inside the range of {j2.name} the upper arm comes down to {lowest:.3f} m next "
                          f"to axis 1 (axis 2 at c1 = {p.c1:g} m), leaving no room for a pedestal; narrow the "
                          f"range of {j2.name}")
    bottom = max(top - CLEAR, p.c1 - math.sqrt(reach1 ** 2 - dx ** 2))  # shoulder box bottom
    x_lo, x_hi = min(0.0, p.a1) - w1, max(0.0, p.a1) + w1
    y_lo = -r4 - 2 * CLEAR                     # elbow across the arm plane to the far side of the upper arm
    y_hi = y_arm + 2 * u
    cyl_y = se3.rot_x(-math.pi / 2)            # a cylinder's z along +y
    return [
        Envelope(0, "pedestal", "cylinder", (r0, top), _T(np.eye(3), (0, 0, top / 2))),
        Envelope(1, "shoulder", "box", (x_hi - x_lo, 2 * w1, w1 + p.c1 - bottom),
                 _T(np.eye(3), ((x_lo + x_hi) / 2, p.b, (w1 - (p.c1 - bottom)) / 2))),
        Envelope(2, "upper_arm", "box", (2 * u, 2 * u, p.c2 + 2 * u), _T(np.eye(3), (0, y_arm + u, p.c2 / 2))),
        Envelope(3, "elbow", "cylinder", (R3, y_hi - y_lo), _T(cyl_y, (0, (y_lo + y_hi) / 2, 0))),
        Envelope(4, "forearm", "cylinder", (r4, tube_end), _T(np.eye(3), (0, 0, tube_end / 2))),
        Envelope(5, "wrist", "cylinder", (r5, L5), _T(cyl_y, (0, 0, 0))),
        Envelope(6, "flange_disc", "cylinder", (r6, t6), _T(np.eye(3), (0, 0, -t6 / 2))),
    ]


def _lowest_in_slab(a1: float, c1: float, u: float, c2: float, r0: float, theta2: np.ndarray) -> float:
    """Lowest height (m) the upper-arm box (x ±u, z −u … c2 + u about axis 2, in the arm plane)
    reaches within |x| ≤ r0 of axis 1, over joint-2 internal angles θ2 from theta2[0] to theta2[1]
    (both ends, and steps that move no corner by more than CLEAR / 2); inf if it never comes
    within r0."""
    step = CLEAR / (2 * (c2 + 2 * u))  # rad: a corner is at most c2 + 2u from axis 2
    th = np.r_[np.arange(theta2[0], theta2[1], step), theta2[1]][:, None]
    x0, z0 = np.array([-u, u, u, -u]), np.array([-u, -u, c2 + u, c2 + u])
    X = a1 + x0 * np.cos(th) + z0 * np.sin(th)   # corners (N, 4), rotated about axis 2 by θ2
    Z = c1 - x0 * np.sin(th) + z0 * np.cos(th)
    low = np.where(np.abs(X) <= r0, Z, np.inf).min(axis=1)
    Xb, Zb = np.roll(X, -1, axis=1), np.roll(Z, -1, axis=1)  # edges to the next corner
    for xs in (-r0, r0):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (xs - X) / (Xb - X)
        z = np.where((t >= 0) & (t <= 1), Z + t * (Zb - Z), np.inf)
        low = np.minimum(low, z.min(axis=1))
    return float(low.min())


def urdf_text(spec: OpwRobotSpec) -> str:
    """The URDF (text) of ``spec``: base_link, link_1 … link_6 with one envelope each (collision and
    visual), revolute (or continuous) joints named as in the spec with their limits and velocities,
    and tool0 on the flange face. Efforts are 0 (unused); the robot is named after the model."""
    p = spec.params
    xyz, axes, R_tool = joint_origins(p)
    D = zero_rotations(p)
    shapes = envelopes(spec)
    robot_name = "".join(c if c.isalnum() else "_" for c in spec.model).strip("_").lower() or "robot"
    root = ET.Element("robot", name=robot_name)
    root.append(ET.Comment(_comment(
        f"{spec.model}: written by fp-cell new from OPW a1 {p.a1:g}, a2 {p.a2:g}, b {p.b:g}, c1 {p.c1:g}, "
        f"c2 {p.c2:g}, c3 {p.c3:g}, c4 {p.c4:g} m, offsets {_deg(p.offsets)} deg, sign corrections "
        f"{[int(s) for s in p.signs]}. Link frames are parallel to base_link at q = 0; tool0 = OPW end frame "
        "(z out of the flange). Collision envelopes are primitives sized from the OPW lengths "
        "(fpcell/cell/opw_urdf.py), not the real arm.")))
    for k, link in enumerate(LINKS):
        el = ET.SubElement(root, "link", name=link)
        for s in (s for s in shapes if s.link == k):
            T = se3.make_T(D[k], np.zeros(3)) @ s.T_opw
            for tag in ("collision", "visual"):
                _geometry(ET.SubElement(el, tag, name=s.name), s, T)
        if k < 6:
            j = spec.joints[k]
            joint = ET.SubElement(root, "joint", name=j.name, type="continuous" if j.endless else "revolute")
            ET.SubElement(joint, "parent", link=link)
            ET.SubElement(joint, "child", link=LINKS[k + 1])
            ET.SubElement(joint, "origin", xyz=_vec(xyz[k]), rpy="0 0 0")
            ET.SubElement(joint, "axis", xyz=_vec(axes[k]))
            limit = {} if j.endless else {"lower": repr(j.lower), "upper": repr(j.upper)}
            ET.SubElement(joint, "limit", **limit, velocity=repr(j.velocity), effort="0")
    fixed = ET.SubElement(root, "joint", name="flange-tool0", type="fixed")
    ET.SubElement(fixed, "parent", link="link_6")
    ET.SubElement(fixed, "child", link="tool0")
    ET.SubElement(fixed, "origin", xyz="0 0 0", rpy=_vec(_snap(se3.rpy_from_R(R_tool))))
    ET.SubElement(root, "link", name="tool0")
    ET.indent(root, "  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def fk_deviation(spec: OpwRobotSpec, urdf_file: Path, samples: int = 1000) -> tuple[float, float]:
    """Largest flange difference (m, rad) between the URDF chain base_link → tool0 in ``urdf_file``
    and the OPW model, on seeded random joint vectors inside the ranges (endless: one turn)."""
    from fpcell.cell.urdf import chain_between, load_urdf
    from fpcell.kinematics import opw
    from fpcell.kinematics.chain import Chain

    chain = Chain.from_urdf_joints(chain_between(load_urdf(urdf_file), "base_link", "tool0"))
    lo = np.array([-math.pi if j.endless else j.lower for j in spec.joints])
    hi = np.array([math.pi if j.endless else j.upper for j in spec.joints])
    q = np.random.default_rng(0).uniform(lo, hi, (samples, 6))
    dp, dr = se3.pose_error(chain.fk(q), opw.fk(spec.params, q))
    return float(dp.max()), float(dr.max())


def _geometry(el: ET.Element, s: Envelope, T: np.ndarray) -> None:
    """Origin and geometry of one envelope; lengths to the µm (well inside CLEAR)."""
    ET.SubElement(el, "origin", xyz=_vec(T[:3, 3], 6), rpy=_vec(_snap(se3.rpy_from_R(T[:3, :3]))))
    g = ET.SubElement(el, "geometry")
    if s.kind == "box":
        ET.SubElement(g, "box", size=_vec(s.size, 6))
    else:
        ET.SubElement(g, "cylinder", radius=_vec(s.size[:1], 6), length=_vec(s.size[1:], 6))


def _T(R: np.ndarray, xyz) -> np.ndarray:
    return se3.make_T(R, np.asarray(xyz, dtype=float))


def _snap(a: np.ndarray) -> np.ndarray:
    """Values within 1e-12 of 0 or ±1 set to them (cos 90° is 6e-17 in floating point)."""
    a = np.asarray(a, dtype=float)
    for v in (0.0, 1.0, -1.0):
        a = np.where(np.abs(a - v) < 1e-12, v, a)
    return a


def _vec(v, digits: int | None = None) -> str:
    """Numbers for an XML attribute: exact (repr), or rounded to ``digits`` decimals."""
    return " ".join(repr(float(x) if digits is None else round(float(x), digits) + 0.0) for x in v)


def _deg(angles) -> list[float]:
    return [round(math.degrees(a), 6) + 0.0 for a in angles]


def _comment(text: str) -> str:
    """Text for an XML comment, which must not hold '--' (nor end in '-')."""
    while "--" in text:
        text = text.replace("--", "- -")
    return f" {text} "
