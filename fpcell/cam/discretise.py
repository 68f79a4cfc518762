"""Resample a course polyline into task points: equal arc-length steps no longer than the
spacing, with extra points wherever a chord would stray from the polyline by more than the
chord tolerance."""

import numpy as np

from fpcell.cam.surface import Surface, SurfaceCurve

MAX_REFINE_ROUNDS = 12


def is_closed(curve: SurfaceCurve, tol: float = 1e-9) -> bool:
    """True for a loop whose last point repeats the first (within ``tol`` m)."""
    return len(curve.points) > 3 and np.linalg.norm(curve.points[-1] - curve.points[0]) <= tol


def resample(surface: Surface, curve: SurfaceCurve, spacing: float, chord_tol: float) -> tuple[SurfaceCurve, bool]:
    """Task points of a course, and whether it is a closed loop (the repeated end point is then
    dropped). Face indices are re-derived for each new point from the two neighbouring input
    faces, so either face convention of the input works."""
    pts = curve.points
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    keep = np.concatenate([seg > 1e-12, [True]])  # drop repeated points (the first of each pair)
    pts, faces = pts[keep], curve.faces[keep]
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    length = cum[-1]
    n = max(1, int(np.ceil(length / spacing - 1e-9)))
    s = np.linspace(0.0, length, n + 1)
    for _ in range(MAX_REFINE_ROUNDS):
        bad = _chord_errors(pts, cum, s) > chord_tol
        if not bad.any():
            break
        s = np.sort(np.concatenate([s, 0.5 * (s[:-1][bad] + s[1:][bad])]))
    closed = is_closed(SurfaceCurve(pts, faces))
    if closed:
        s = s[:-1]
    points, new_faces = _interpolate(surface, pts, faces, cum, s)
    return SurfaceCurve(points, new_faces), closed


def _chord_errors(pts: np.ndarray, cum: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Largest distance (m) of the polyline's vertices from each chord between samples s."""
    err = np.zeros(len(s) - 1)
    inner = np.flatnonzero((cum > s[0]) & (cum < s[-1]))
    if inner.size == 0:
        return err
    k = np.searchsorted(s, cum[inner], side="right") - 1  # interval of each inner vertex
    a, b = _point_at(pts, cum, s[k]), _point_at(pts, cum, s[k + 1])
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", pts[inner] - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
    d = np.linalg.norm(pts[inner] - (a + t[:, None] * ab), axis=1)
    np.maximum.at(err, k, d)
    return err


def _point_at(pts: np.ndarray, cum: np.ndarray, s: np.ndarray) -> np.ndarray:
    i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(cum) - 2)
    w = ((s - cum[i]) / np.maximum(cum[i + 1] - cum[i], 1e-300))[:, None]
    return (1 - w) * pts[i] + w * pts[i + 1]


def _interpolate(surface: Surface, pts, faces, cum, s):
    """Points at arc lengths s and, for each, whichever of its segment's two end faces contains
    it best (largest smallest barycentric coordinate)."""
    i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(cum) - 2)
    w = ((s - cum[i]) / np.maximum(cum[i + 1] - cum[i], 1e-300))[:, None]
    p = (1 - w) * pts[i] + w * pts[i + 1]
    cand = np.stack([faces[i], faces[i + 1]], axis=1)
    score = np.stack([surface.barycentric(cand[:, k], p).min(axis=1) for k in range(2)], axis=1)
    return p, cand[np.arange(len(s)), np.argmax(score, axis=1)]
