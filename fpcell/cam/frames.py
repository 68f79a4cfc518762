"""Task frames (seed 000 §3.1): origin on the surface, Z = outward smooth surface normal,
X = path tangent projected onto the tangent plane, Y = Z × X."""

import numpy as np

from fpcell.cam.surface import Surface, SurfaceCurve


def tangents(points: np.ndarray, closed: bool) -> np.ndarray:
    """Unit tangents (n, 3) by central differences (one-sided at the ends of an open course)."""
    if closed:
        d = np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0)
    else:
        d = np.empty_like(points)
        d[1:-1] = points[2:] - points[:-2]
        d[0], d[-1] = points[1] - points[0], points[-1] - points[-2]
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def reversed_course(frames: np.ndarray) -> np.ndarray:
    """Task frames (n, 4, 4) of a course laid the other way: the points in reverse order, each
    frame turned by π about its Z (X keeps pointing along the direction of travel)."""
    out = frames[::-1].copy()
    out[:, :3, :2] *= -1.0
    return out


def task_frames(surface: Surface, curve: SurfaceCurve, closed: bool) -> np.ndarray:
    """Frames T_part_task (n, 4, 4), orthonormal and right-handed to rounding (~1e-15)."""
    z = surface.normals_at(curve.faces, curve.points)
    t = tangents(curve.points, closed)
    x = t - np.einsum("ij,ij->i", t, z)[:, None] * z
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    T = np.zeros((len(z), 4, 4))
    T[:, :3, 0], T[:, :3, 1], T[:, :3, 2], T[:, :3, 3] = x, y, z, curve.points
    T[:, 3, 3] = 1.0
    return T
