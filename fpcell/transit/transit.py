"""Collision-free transit from one course's end to the next course's start (seed 001 §III.B–E).

A transit is: retract (lift along the tool's −Z at the end of course a), a joint path from the
retract point to the approach point, and the approach (down onto the start of course b). The way
across is the first of:

0. When the straight joint motion from the retract point to the approach point is free, that is the
   way across (each joint straight from rest to rest: the fastest shape, and no search). Else the
   way across is searched in joint space (``rrt``: RRT-Connect, ``joint_search_samples``) and
   shortcut; e.g. where the wrist must turn half a turn clear of the part. Only when that finds
   nothing does the workspace search run: a TCP path through the empty cells (``search``), then
1. TCP positions: the shortcut cell path; orientation interpolated (slerp) from the retract pose to
   the approach pose and positioner axes linearly from course a's end to course b's start, both by
   the fraction of TCP path length.
2. Robot joints at each point by IK with branch continuity: forwards from the retract point on its
   branch, nearest turn variant, within limits. When the approach is on another branch, also
   backwards from the approach point on its branch, joined where the joint step is smallest. A
   point whose IK fails or whose configuration collides may tilt the tool within the orientation
   window (rotations about axes in the tool's XY plane, then about its Z axis).
3. Every joint segment is checked for collision, every link of robot and positioner, at samples no
   more than ``joint_step`` apart in any joint. A colliding segment is split at its TCP midpoint
   (up to ``max_refine`` times); when that cannot help, the cell where it failed is taken out of the
   free space and the search runs again (up to ``max_replans`` times).

Configurations are rows (J,) = robot joints (6) then positioner axes (nP), rad.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from fpcell.cell.collision import CollisionWorld
from fpcell.cell.model import Cell
from fpcell.core import se3
from fpcell.core.errors import InfeasibleError
from fpcell.transit.config import TransitConfig
from fpcell.transit.joints import branch_of, continue_ik, interpolate, shortcut, tcp_pose
from fpcell.transit.retract import approach, retract
from fpcell.transit.rrt import rrt_connect
from fpcell.transit.search import CellSearch, NoCellPath
from fpcell.transit.workspace import Workspace, decompose


@dataclass(frozen=True)
class TransitReport:
    """How a transit was found: leaves on the A* path and expanded by it, TCP points after
    shortcutting, joint waypoints of the path, TCP path length (m, from the waypoints' FK, retract
    and approach included), configurations collision-checked (nodes and dense samples), cells
    taken out of the free space, waypoints with a tilted tool, whether a middle point was used,
    the IK branches at start and goal, how the way across was found ("straight", "workspace" or
    "joint space") and the duration estimate (s): retract and approach at the approach speed plus
    each path segment at its slowest joint's full speed."""

    cells_visited: int
    cells_expanded: int
    tcp_points: int
    waypoints: int
    tcp_length: float
    checks: int
    replans: int
    blocked: tuple[int, ...]
    tilted: int
    middle_point: bool
    branches: tuple[int, int]
    search: str
    duration_estimate: float


@dataclass(frozen=True)
class Transit:
    """Joint waypoints (k, J) rad: ``retract`` from course a's end, ``path`` from the retract point
    to the approach point, ``approach`` down to course b's start; consecutive parts share their
    joining row."""

    retract: np.ndarray
    path: np.ndarray
    approach: np.ndarray
    report: TransitReport

    @property
    def q(self) -> np.ndarray:
        """All waypoints (k, J), the shared rows once."""
        return np.vstack([self.retract, self.path[1:], self.approach[1:]])


@dataclass
class _Node:
    p: np.ndarray      # TCP position in the world (3,)
    s: float           # fraction of the TCP path
    q: np.ndarray      # configuration (J,)
    forward: bool      # on the forward chain (start's branch) or the backward one
    depth: int = 0     # midpoint splits that made it
    tilted: bool = False


@dataclass
class _Failure(Exception):
    point: np.ndarray
    reason: str


@dataclass
class _Run:
    """State of one transit's planning: configurations checked so far and the guide of the
    current TCP path (its end configurations and the slerp of the TCP orientation)."""

    checks: int = 0
    guide: tuple = ()


class TransitPlanner:
    """Plans transits in one cell. The workspace decomposition (``workspace.decompose`` with the
    positioner configurations ``placements`` (s, nP) the transits pass through) is built when the
    workspace search first needs it: most transits are straight or found in joint space."""

    def __init__(self, cell: Cell, world: CollisionWorld, placements: np.ndarray, cfg: TransitConfig):
        self.cell, self.world, self.placements, self.cfg = cell, world, placements, cfg
        self.n_R = cell.robot.chain.n_joints
        self.T_rbase_world = se3.inv(cell.T_world_robot)
        self.T_tcp_flange = se3.inv(cell.tool.T_flange_tcp)
        self.window = _window_rotations(cfg.orientation_window)

    @cached_property
    def ws(self) -> Workspace:
        return decompose(self.cell, self.placements, self.cfg)

    @cached_property
    def search(self) -> CellSearch:
        return CellSearch(self.ws, self.cfg, self.cell.T_world_robot[:3, :3] @ self.cell.robot.chain.axes[0])

    def plan(self, q_end: np.ndarray, q_start: np.ndarray, name_a: str = "a", name_b: str = "b",
             lift_end: bool = True, lift_start: bool = True) -> Transit:
        """The transit from configuration ``q_end`` (J,) at the end of course ``name_a`` to
        ``q_start`` (J,) at the start of course ``name_b``; without ``lift_end`` / ``lift_start``
        that end is not on a course (HOME) and gets no retract / approach. InfeasibleError naming
        both ends and the reason when the retract, approach or transit cannot be made collision-free."""
        label = f"transit {name_a} → {name_b}"
        cfg, run = self.cfg, _Run()
        q_end, q_start = np.asarray(q_end, dtype=float), np.asarray(q_start, dtype=float)
        up = retract(self.cell, q_end, cfg.retract, cfg.retract_step,
                     f"{label}: retract at the end of {name_a}") if lift_end else q_end[None]
        down = approach(self.cell, q_start, cfg.retract, cfg.retract_step,
                        f"{label}: approach to {name_b}") if lift_start else q_start[None]
        for part, what in ((up, f"retract at the end of {name_a}" if lift_end else name_a),
                           (down, f"approach to {name_b}" if lift_start else name_b)):
            hit = self._first_collision(part, run)
            if hit is not None:
                raise InfeasibleError(f"{label}: the {what} collides ({hit[1]}); reduce transit.retract_mm "
                                      "or check the course's configuration")
        if self._segment_free(up[-1], down[0], run):
            return self._transit(up, np.stack([up[-1], down[0]]), down, run, None, set(), 0, "straight")
        path = self._joint_search(up[-1], down[0], run)
        if path is not None:
            return self._transit(up, path, down, run, None, set(), 0, "joint space")
        return self._workspace_search(up, down, run, label)

    def _workspace_search(self, up: np.ndarray, down: np.ndarray, run: _Run, label: str) -> Transit:
        """The transit whose way across follows a TCP path through the empty cells (steps 1–3 of
        the module docstring); InfeasibleError when there is none, after the joint-space search."""
        cfg = self.cfg
        blocked: set[int] = set()
        failure = ""
        for _ in range(cfg.max_replans + 1):
            try:
                cp = self.search.path(self._tcp(up[-1]), self._tcp(down[0]), blocked)
            except NoCellPath as e:
                failure = f"{e}" + (f" after {len(blocked)} cells were taken out of the free space "
                                    f"(last: {failure})" if blocked else "")
                break
            try:
                nodes = self._joint_path(cp.points, up[-1], down[0], run)
            except _Failure as f:
                failure = f"{f.reason} at {np.round(f.point, 3).tolist()} m"
                blocked.add(self._leaf_to_block(f.point, cp.leaves, blocked))
                continue
            path = np.stack([n.q for n in nodes])
            return self._transit(up, path, down, run, cp, blocked, sum(n.tilted for n in nodes), "workspace")
        else:
            failure = (f"no collision-free joint path after taking {len(blocked)} cells out of the free space "
                       f"(transit.max_replans); last failure: {failure}")
        raise InfeasibleError(f"{label}: the joint-space search found no way across in {cfg.joint_search_samples} "
                              f"samples (transit.joint_search_samples), nor the workspace search: {failure}")

    def _transit(self, up: np.ndarray, path: np.ndarray, down: np.ndarray, run: _Run, cp, blocked: set[int],
                 tilted: int, search: str) -> Transit:
        """The transit of the lifts and the way across ``path`` (k, J), found by ``search``
        (with "workspace", its CellPath ``cp``)."""
        q_all = np.vstack([up, path[1:], down[1:]])
        report = TransitReport(
            cells_visited=len(cp.leaves) if cp else 0, cells_expanded=cp.expanded if cp else 0,
            tcp_points=len(cp.points) if cp else 0, waypoints=len(path), tcp_length=self._tcp_length(q_all),
            checks=run.checks, replans=len(blocked), blocked=tuple(sorted(blocked)), tilted=tilted,
            middle_point=bool(cp and cp.middle_point),
            branches=(branch_of(self.cell.robot, up[-1, :self.n_R]), branch_of(self.cell.robot, down[0, :self.n_R])),
            search=search,
            duration_estimate=((len(up) > 1) + (len(down) > 1)) * self.cfg.retract / self.cfg.approach_speed
            + self._segment_time(path))
        return Transit(up, path, down, report)

    def _joint_search(self, q_a: np.ndarray, q_b: np.ndarray, run: _Run) -> np.ndarray | None:
        """A shortcut collision-free joint polyline (k, J) from q_a to q_b by RRT-Connect, or None."""
        cfg, robot, positioner = self.cfg, self.cell.robot.limits, self.cell.positioner.limits
        if cfg.joint_search_samples == 0:
            return None

        path = rrt_connect(q_a, q_b, lambda p, q: self._segment_free(p, q, run), np.concatenate([robot.lower, positioner.lower]),
                           np.concatenate([robot.upper, positioner.upper]),
                           np.concatenate([robot.velocity, positioner.velocity]), cfg.joint_search_samples)
        return None if path is None else path[shortcut(self.world, self.n_R, path, cfg.joint_step)]

    # ------------------------------------------------------------------ joint path

    def _joint_path(self, points: np.ndarray, q_a: np.ndarray, q_b: np.ndarray, run: _Run) -> list[_Node]:
        """Checked configurations along the TCP points (m, 3), first q_a, last q_b; _Failure at
        the TCP point where no collision-free configuration or segment was found."""
        robot, n_R = self.cell.robot, self.n_R
        b_a, b_b = branch_of(robot, q_a[:n_R]), branch_of(robot, q_b[:n_R])
        length = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
        s = length / length[-1] if length[-1] > 0 else np.linspace(0.0, 1.0, len(points))
        run.guide = (q_a, q_b, Slerp([0.0, 1.0], Rotation.from_matrix(
            np.stack([tcp_pose(self.cell, q_a)[:3, :3], tcp_pose(self.cell, q_b)[:3, :3]]))))
        m = len(points)
        fwd = [_Node(points[0], 0.0, q_a, True)]
        for k in range(1, m - 1):
            node = self._solve(points[k], s[k], b_a, fwd[-1].q, True, run)
            if node is None:
                break
            fwd.append(node)
        if b_a == b_b:
            if len(fwd) < m - 1:
                raise _Failure(points[len(fwd)], f"no collision-free IK on branch {b_a} within the orientation window")
            nodes = fwd + [_Node(points[-1], 1.0, q_b, True)]
        else:
            nodes = self._join(fwd, points, s, b_b, q_b, run)
        return self._refine(nodes, run)

    def _join(self, fwd: list[_Node], points, s, b_b: int, q_b: np.ndarray, run: _Run) -> list[_Node]:
        """Forward chain + backward chain from q_b on branch b_b, joined at the segment whose
        slowest joint takes the least time."""
        m = len(points)
        bwd = [_Node(points[-1], 1.0, q_b, False)]
        for k in range(m - 2, 0, -1):
            node = self._solve(points[k], s[k], b_b, bwd[-1].q, False, run)
            if node is None:
                break
            bwd.append(node)
        bwd = bwd[::-1]  # bwd[i] is at point m − len(bwd) + i
        first_b = m - len(bwd)
        joins = [k for k in range(len(fwd)) if k + 1 >= first_b]  # fwd[0..k] + bwd from point k + 1
        if not joins:
            raise _Failure(points[len(fwd)], "no collision-free IK on either branch within the orientation window")
        v = np.concatenate([self.cell.robot.limits.velocity, self.cell.positioner.limits.velocity])
        k = min(joins, key=lambda k: float((np.abs(bwd[k + 1 - first_b].q - fwd[k].q) / v).max()))
        return fwd[:k + 1] + bwd[k + 1 - first_b:]

    def _refine(self, nodes: list[_Node], run: _Run) -> list[_Node]:
        """Check every segment densely; split colliding ones at their TCP midpoint."""
        robot, i = self.cell.robot, 0
        while i < len(nodes) - 1:
            a, b = nodes[i], nodes[i + 1]
            hit = self._first_collision(interpolate(a.q, b.q, self.cfg.joint_step), run)
            if hit is None:
                i += 1
                continue
            q_hit, pair = hit
            if a.forward == b.forward and max(a.depth, b.depth) < self.cfg.max_refine:
                ref = a if a.forward else b
                mid = self._solve((a.p + b.p) / 2, (a.s + b.s) / 2, branch_of(robot, ref.q[:self.n_R]),
                                  ref.q, a.forward, run)
                if mid is not None:
                    mid.depth = max(a.depth, b.depth) + 1
                    nodes.insert(i + 1, mid)
                    continue
            raise _Failure(self._tcp(q_hit)[:3], f"the motion collides ({pair})")
        return nodes

    def _solve(self, p: np.ndarray, s: float, branch: int, q_ref: np.ndarray, forward: bool,
               run: _Run) -> _Node | None:
        """A collision-free configuration with the TCP at p (3,) at path fraction s on ``branch``
        near q_ref (J,): the interpolated orientation first, then the orientation window."""
        q_a, q_b, slerp = run.guide
        q_P = q_a[self.n_R:] + s * (q_b[self.n_R:] - q_a[self.n_R:])
        T = se3.make_T(slerp([s]).as_matrix()[0], p)
        for rotations in (np.eye(3)[None], self.window):
            if not len(rotations):
                continue
            T_world_tcp = np.repeat(T[None], len(rotations), axis=0)
            T_world_tcp[:, :3, :3] = T[:3, :3] @ rotations
            q_R = continue_ik(self.cell.robot, self.T_rbase_world @ T_world_tcp @ self.T_tcp_flange, branch,
                              q_ref[:self.n_R])
            ok = np.flatnonzero(~np.isnan(q_R).any(axis=1))
            if not ok.size:
                continue
            q = np.hstack([q_R[ok], np.broadcast_to(q_P, (len(ok), len(q_P)))])
            res = self.world.check(q[:, :self.n_R], q[:, self.n_R:], include_head_part=True, include_positioner=True)
            run.checks += len(q)
            free = np.flatnonzero(~res.collides)
            if free.size:
                tilted = rotations is self.window
                return _Node(p, s, q[free[0]], forward, tilted=tilted)
        return None

    def _segment_free(self, q_a: np.ndarray, q_b: np.ndarray, run: _Run) -> bool:
        """Whether the straight joint motion q_a → q_b (J,) is free, checked every joint_step."""
        return self._first_collision(interpolate(q_a, q_b, self.cfg.joint_step), run) is None

    def _first_collision(self, q: np.ndarray, run: _Run) -> tuple[np.ndarray, str] | None:
        """The first colliding configuration of q (n, J) and its pair name, or None."""
        res = self.world.check(q[:, :self.n_R], q[:, self.n_R:], include_head_part=True, include_positioner=True)
        run.checks += len(q)
        hit = np.flatnonzero(res.collides)
        if not hit.size:
            return None
        return q[hit[0]], res.pair_names[res.pair[hit[0]]]

    # ------------------------------------------------------------------ helpers

    def _leaf_to_block(self, point: np.ndarray, leaves: tuple[int, ...], blocked: set[int]) -> int:
        """The free leaf holding ``point``, else the path leaf nearest to it."""
        leaf = int(self.ws.locate(point[None])[0])
        if leaf >= 0 and leaf not in blocked:
            return leaf
        free = [n for n in leaves if n not in blocked]
        if not free:
            return leaf
        d = np.linalg.norm(self.search.centres[free] - point, axis=1)
        return int(free[int(np.argmin(d))])

    def _tcp(self, q: np.ndarray) -> np.ndarray:
        return tcp_pose(self.cell, q)[:3, 3]

    def _tcp_length(self, q: np.ndarray) -> float:
        """TCP path length (m) in the world over the waypoints q (k, J)."""
        T = self.cell.robot.fk(q[:, :self.n_R]) @ self.cell.tool.T_flange_tcp
        return float(np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1).sum())

    def _segment_time(self, q: np.ndarray) -> float:
        v = np.concatenate([self.cell.robot.limits.velocity, self.cell.positioner.limits.velocity])
        return float((np.abs(np.diff(q, axis=0)) / v).max(axis=1).sum())


def _window_rotations(window: float) -> np.ndarray:
    """Tool rotations (K, 3, 3) of the orientation window, smallest first: tilts of window/2 and
    window about 8 axes in the tool's XY plane, then turns of ±window/2, ±window about its Z."""
    if window <= 0:
        return np.zeros((0, 3, 3))
    vecs = []
    for angle in (window / 2, window):
        for az in np.arange(8) * np.pi / 4:
            vecs.append(angle * np.array([np.cos(az), np.sin(az), 0.0]))
    for angle in (window / 2, -window / 2, window, -window):
        vecs.append([0.0, 0.0, angle])
    return Rotation.from_rotvec(np.array(vecs)).as_matrix()
