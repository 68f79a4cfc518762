"""Typed config of fp-graph (the ``graph`` section), SI inside."""

from dataclasses import dataclass

import numpy as np

from fpcell.cell.model import Cell
from fpcell.core.fields import Fields, SourceMap, source_of
from fpcell.core.worksize import MAX_POSITIONER_SAMPLES, check_size, count


@dataclass(frozen=True)
class GraphConfig:
    """Positioner sample values per axis (tuple of (m_a,) arrays, rad) and the range each axis may
    take (``axis_ranges``: (lower, upper) rad, its ``range_deg`` or else its limits; an endless
    axis its limits; stage II of fp-plan stays inside it too), singularity margins, collision
    mode, course selection patterns and the directions built (forward | both)."""

    axis_samples: tuple[np.ndarray, ...]
    axis_ranges: tuple[tuple[float, float], ...]
    wrist_min: float
    elbow_min: float
    shoulder_min: float
    planar_min: float
    collision: str
    courses: tuple[str, ...]
    directions: str

    @property
    def grid(self) -> np.ndarray:
        """All positioner samples (m, nP), the last axis varying fastest."""
        mesh = np.meshgrid(*self.axis_samples, indexing="ij")
        return np.stack([g.ravel() for g in mesh], axis=1)

    @property
    def grid_shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axis_samples)


def graph_config(section: dict, cell: Cell, source: str | SourceMap) -> GraphConfig:
    """Check the effective ``graph`` section against the cell's positioner."""
    f = Fields(section, source, "graph")
    axes = f.items("positioner")
    lim = cell.positioner.limits
    if len(axes) != len(lim.names):
        f.fail(f"expected {len(lim.names)} entries (one per axis of the {cell.name} positioner: "
               f"{', '.join(lim.names)}), got {len(axes)}", "positioner")
    spans = []  # per axis: its Fields, step_deg, first sample and step (rad), number of samples
    ranges = []  # per axis: (lower, upper) rad it may take
    for a, name, lo, hi, endless in zip(axes, lim.names, lim.lower, lim.upper, lim.endless):
        if a.has("axis") and a.string("axis") != name:
            a.fail(f"expected axis {name} here (axes in base-to-flange order)", "axis")
        step_deg = a.number("step_deg", positive=True, maximum=360)
        step = np.radians(step_deg)
        if a.has("range_deg"):
            r = np.radians(a.vector("range_deg", 2))
            if not r[0] < r[1]:
                a.fail("expected [lower, upper] with lower < upper", "range_deg")
            if not endless and (r[0] < lo - 1e-9 or r[1] > hi + 1e-9):
                a.fail(f"range {np.degrees(r).round(3).tolist()} deg leaves the axis limits "
                       f"[{np.degrees(lo):g}, {np.degrees(hi):g}] deg", "range_deg")
            if endless and r[1] - r[0] > 2 * np.pi + 1e-9:
                a.fail(f"range {np.degrees(r).round(3).tolist()} deg is more than one turn of the endless axis",
                       "range_deg")
            spans.append((a, step_deg, r[0], step, _count(r[0], r[1], step)))
            ranges.append((float(r[0]), float(r[1])) if not endless else (float(lo), float(hi)))
        elif endless:  # one turn from -180 deg, without its end
            spans.append((a, step_deg, -np.pi, step, _count(0.0, 2 * np.pi, step, end=1)))
            ranges.append((float(lo), float(hi)))
        else:
            spans.append((a, step_deg, lo, step, _count(lo, hi, step)))
            ranges.append((float(lo), float(hi)))
        a.done()
    check_size(float(np.prod([n for *_, n in spans])), MAX_POSITIONER_SAMPLES,
               "positioner samples per task point", source_of(source, "graph.positioner"),
               " × ".join(f"{a.path('step_deg')} = {deg:g} deg ({count(n)} samples)" for a, deg, *_, n in spans),
               "raise step_deg or narrow range_deg")
    samples = [lo + step * np.arange(int(n)) for *_, lo, step, n in spans]
    s = f.sub("singularity")
    cfg = GraphConfig(
        axis_samples=tuple(samples),
        axis_ranges=tuple(ranges),
        wrist_min=s.number("wrist_min", nonnegative=True, below=1),
        elbow_min=s.number("elbow_min", nonnegative=True, below=1),
        shoulder_min=s.number("shoulder_min_m", nonnegative=True, maximum=10),
        planar_min=s.number("planar_min", nonnegative=True, below=1),
        collision=f.string("collision", choices=("exact", "lazy")),
        courses=tuple(_strings(f, "courses")),
        # artefacts of graph schema 1.0 predate the key: their graphs are forward only
        directions=f.string("directions", choices=("forward", "both")) if f.has("directions") else "forward")
    s.done()
    f.done()
    return cfg


def _count(lo: float, hi: float, step: float, end: int = 0) -> float:
    """How many samples lo, lo + step, … up to hi there are: hi itself too when the step divides
    the range, unless ``end`` = 1 (a float, inf for a step of almost 0: it is checked against the
    cap before it becomes an array's length)."""
    with np.errstate(over="ignore", divide="ignore"):
        return float(np.floor((hi - lo) / step + 1e-9 * (1 - 2 * end)) + 1)


def _strings(f: Fields, key: str) -> list[str]:
    value = f.raw(key)
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        f.fail("expected a list of course ids or patterns", key)
    return value
