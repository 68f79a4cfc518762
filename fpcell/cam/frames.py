"""Task frames (seed 000 §3.1): origin on the course, Z = outward surface normal, X = the
course's tangent made normal to Z, Y = Z × X (made by fpcell.cam.smoothing)."""

import numpy as np


def reversed_course(frames: np.ndarray) -> np.ndarray:
    """Task frames (n, 4, 4) of a course laid the other way: the points in reverse order, each
    frame turned by π about its Z (X keeps pointing along the direction of travel)."""
    out = frames[::-1].copy()
    out[:, :3, :2] *= -1.0
    return out
