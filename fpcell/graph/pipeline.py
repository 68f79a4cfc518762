"""fp-graph as a library call: path artefact + cell + graph config → graph artefact + report."""

import contextlib
import fnmatch
import time
from dataclasses import dataclass

import numpy as np

from fpcell.cam.artefact import PathArtefact
from fpcell.cam.frames import reversed_course
from fpcell.cell.model import Cell
from fpcell.core.digest import digest_json
from fpcell.core.errors import ConfigError
from fpcell.core.fields import SourceMap, source_of
from fpcell.core.signals import worker_pool
from fpcell.core.worksize import MAX_GRAPH_NODES, check_size
from fpcell.graph.artefact import KIND, SCHEMA, CourseGraph, GraphArtefact
from fpcell.graph.build import Nodes, evaluate
from fpcell.graph.config import GraphConfig, graph_config
from fpcell.graph.status import ADMISSIBLE, STATUS_NAMES, Status
from fpcell.io import Envelope

CHUNK_NODES = 400_000  # task points are evaluated in batches of about this many nodes


@dataclass(frozen=True)
class Infeasible:
    """A task point without any admissible node: course, index in the course, dominant reason."""

    course_id: str
    point: int
    reason: str


def select_courses(path: PathArtefact, patterns: tuple[str, ...], source: str | SourceMap) -> list[int]:
    """Indices of the path's courses matching any pattern (all if none); error if one matches nothing."""
    ids = [str(c) for c in path.course_id]
    if not patterns:
        return list(range(len(ids)))
    chosen = set()
    for pat in patterns:
        hits = [i for i, cid in enumerate(ids) if fnmatch.fnmatchcase(cid, pat)]
        if not hits:
            raise ConfigError(f"{source_of(source, 'graph.courses')}: graph.courses: '{pat}' matches no course of the "
                              f"path (courses: {', '.join(ids[:6])}{', …' if len(ids) > 6 else ''})")
        chosen.update(hits)
    return sorted(chosen)


_WORKER: tuple = ()  # (cell, cfg, grid, world) inherited by forked workers


def _stored(nodes: Nodes) -> Nodes:
    """Nodes as the artefact stores them: q_R float32, NaN where the status is JOINT_LIMIT
    (nothing plans on those; NaN runs compress to little and cross process pipes quickly)."""
    q_R = nodes.q_R.astype(np.float32)
    q_R[nodes.status == Status.JOINT_LIMIT] = np.nan
    return Nodes(q_R, nodes.status, nodes.turns, nodes.pair)


def _evaluate_chunk(frames: np.ndarray) -> Nodes:
    cell, cfg, grid, world = _WORKER
    return _stored(evaluate(cell, cfg, frames, grid, world))


def build_graph(path: PathArtefact, path_digest: str, cell: Cell, section: dict, source: str | SourceMap,
                world=None, progress=None, timings: dict | None = None,
                jobs: int = 1) -> tuple[GraphArtefact, list[Infeasible], dict]:
    """Evaluate every node of the selected courses (with ``graph.directions: both`` each also
    reversed, right after it). Returns the artefact, the infeasible task points of the forward
    courses (a reversed course is an option fp-plan may drop), and the run's figures. ``jobs`` > 1 evaluates chunks of task points in forked worker
    processes (the same chunks, so the same result as ``jobs`` = 1); ``timings`` collects seconds
    per phase in the serial case."""
    global _WORKER
    cfg: GraphConfig = graph_config(section, cell, source)
    if cfg.collision == "exact" and world is None:
        from fpcell.cell.collision import CollisionWorld
        world = CollisionWorld(cell)
    grid = cfg.grid
    chunk = max(1, CHUNK_NODES // (len(grid) * 8))
    if jobs > 1:
        chunk = max(1, min(chunk, 2000 // (4 * jobs)))  # enough chunks to keep every worker busy
    courses, infeasible = [], []
    t0 = time.perf_counter()
    directions = (False, True) if cfg.directions == "both" else (False,)
    todo = []  # (course, reversed, its path rows in laying order, its task frames)
    for c in select_courses(path, cfg.courses, source):
        rows = np.arange(path.course_start[c], path.course_start[c + 1])
        for backwards in directions:
            todo.append((c, backwards, rows[::-1] if backwards else rows,
                         reversed_course(path.frames[rows]) if backwards else path.frames[rows]))
    points = sum(len(frames) for *_, frames in todo)
    check_size(points * len(grid) * cell.robot.branches, MAX_GRAPH_NODES, "nodes",
               source_of(source, "graph.positioner"),
               f"{len(grid):,} positioner samples per task point (graph.positioner) × {points:,} task points "
               f"(graph.courses, graph.directions) × {cell.robot.branches} IK branches",
               "raise graph.positioner step_deg or build fewer courses at a time (graph.courses)")
    batches = [(k, frames[s:s + chunk]) for k, (_, _, _, frames) in enumerate(todo) for s in range(0, len(frames), chunk)]
    _WORKER = (cell, cfg, grid, world)  # before the workers fork
    with worker_pool(jobs) if jobs > 1 else contextlib.nullcontext() as pool:
        if pool is not None:
            results = pool.imap(_evaluate_chunk, [frames for _, frames in batches])  # in order, workers run ahead
        else:
            def serial():
                done = np.zeros(len(todo), np.int64)
                for k, frames in batches:
                    yield _stored(evaluate(cell, cfg, frames, grid, world, timings))
                    c, backwards, rows, _ = todo[k]
                    done[k] += len(frames)
                    if progress:
                        progress(f"{path.course_id[c]}{' reversed' if backwards else ''}: {done[k]}/{len(rows)} task points")
            results = serial()
        for k, (c, backwards, rows, frames) in enumerate(todo):
            parts = [next(results) for _ in range(sum(1 for b, _ in batches if b == k))]
            status = np.concatenate([p.status for p in parts])
            counts = np.stack([(status == s).sum(axis=(1, 2)) for s in Status], axis=1).astype(np.int32)
            cid = str(path.course_id[c])
            courses.append(CourseGraph(cid, rows - path.course_start[c], frames, np.concatenate([p.q_R for p in parts]),
                                       status, np.concatenate([p.turns for p in parts]),
                                       np.concatenate([p.pair for p in parts]), counts, backwards))
            admissible = counts[:, list(ADMISSIBLE)].sum(axis=1)
            for i in np.flatnonzero(admissible == 0) if not backwards else ():  # a reversed course is an option only
                reason = STATUS_NAMES[int(np.argmax(counts[i, 1:])) + 1]
                infeasible.append(Infeasible(cid, int(i), reason))
    _WORKER = ()
    elapsed = time.perf_counter() - t0
    pair_names = tuple(world.pair_names) if world is not None else ()
    summary = _summary(courses, infeasible, cfg, grid, cell.reference)
    inputs = {"path": path_digest, "cell": cell.digest, "config": digest_json({"graph": section})}
    env = Envelope.new(KIND, SCHEMA, inputs, {"graph": section}, summary)
    art = GraphArtefact(env, grid, np.array(cfg.grid_shape), STATUS_NAMES, pair_names, tuple(courses))
    return art, infeasible, {"total_s": elapsed}


def _summary(courses: list[CourseGraph], infeasible: list[Infeasible], cfg: GraphConfig, grid,
             cell_dir: str) -> dict:
    per_course = []
    for c in courses:
        totals = c.counts.sum(axis=0)
        per_course.append({
            "id": c.course_id, "reversed": c.reversed, "points": int(len(c.path_index)),
            "nodes": int(c.status.size), "admissible": int(totals[list(ADMISSIBLE)].sum()),
            "by_status": {name: int(v) for name, v in zip(STATUS_NAMES, totals)},
            "min_admissible_per_point": int(c.counts[:, list(ADMISSIBLE)].sum(axis=1).min()),
        })
    return {"courses": per_course, "positioner_samples": int(len(grid)), "cell": cell_dir, "grid_shape": list(cfg.grid_shape),
            "branches": int(courses[0].status.shape[2]) if courses else 0, "collision": cfg.collision,
            "infeasible_points": len(infeasible)}
