"""Discretisation, task frames and curvature analytics on surfaces with known answers."""

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st

from fpcell.cam.analytics import course_curvature, ply_coverage
from fpcell.cam.discretise import _chord_errors, resample
from fpcell.cam.frames import reversed_course, task_frames
from fpcell.cam.surface import Surface, SurfaceCurve


def plate(n=40, size=1.0):
    """A flat square plate z = 0, finely triangulated, normals +z."""
    g = np.linspace(0, size, n + 1)
    x, y = np.meshgrid(g, g, indexing="ij")
    v = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    idx = np.arange(v.shape[0]).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return Surface.from_mesh(trimesh.Trimesh(v, f, process=False))


def cylinder(r=0.3, length=1.0, sections=256):
    mesh = trimesh.creation.cylinder(radius=r, height=length, sections=sections)
    return Surface.from_mesh(mesh, np.array([0.0, 0.0, 1.0]), (np.radians(80), np.radians(100)))


def on_surface(surface, points):
    """A SurfaceCurve of points lying on the surface, with their nearest faces."""
    _, _, faces = trimesh.proximity.closest_point(surface.mesh, points)
    return SurfaceCurve(points, faces)


def plate_polyline(surface, corners, n=40, size=1.0):
    """A polyline through ``corners`` on ``plate()`` with a point at every edge crossing, so that
    consecutive points share a face (the contract of generator output)."""
    g = np.linspace(0, size, n + 1)
    pts = []
    for a, b in zip(corners[:-1], corners[1:]):
        d = b - a
        ts = [0.0, 1.0]
        for axis_value in (lambda p: p[0], lambda p: p[1], lambda p: p[0] - p[1]):
            va, vb = axis_value(a), axis_value(b)
            levels = g if axis_value(np.array([1.0, 1.0])) != 0 else np.concatenate([g, -g])
            if abs(vb - va) > 1e-15:
                t = (levels - va) / (vb - va)
                ts += list(t[(t > 0) & (t < 1)])
        ts = np.unique(np.round(ts, 14))
        pts += list(a + ts[:-1, None] * d)
    pts.append(corners[-1])
    pts = np.array(pts)
    _, _, seg_faces = trimesh.proximity.closest_point(surface.mesh, 0.5 * (pts[1:] + pts[:-1]))
    return SurfaceCurve(pts, np.append(seg_faces, seg_faces[-1]))


@given(st.floats(0.0, np.pi), st.floats(0.003, 0.05))
@settings(max_examples=25, deadline=None)
def test_straight_course_resampled_evenly(angle, spacing):
    s = plate()
    d = np.array([np.cos(angle), np.sin(angle), 0.0])
    p0 = np.array([0.5, 0.5, 0.0]) - 0.4 * d
    pts = np.array([p0, p0 + 0.8 * d])
    out, closed = resample(s, plate_polyline(s, pts), spacing, 1e-4)
    assert not closed
    steps = np.linalg.norm(np.diff(out.points, axis=0), axis=1)
    assert np.allclose(steps, steps[0], atol=1e-12) and steps[0] <= spacing + 1e-12
    assert np.allclose(out.points[[0, -1]], pts[[0, -1]], atol=1e-12)
    bary = s.barycentric(out.faces, out.points)
    assert bary.min() > -1e-9  # every point lies in its face


def test_chord_refinement_bounds_the_error():
    s = plate()
    pts = np.array([[0.1, 0.1, 0], [0.3, 0.3, 0], [0.9, 0.1, 0]])  # a kink the chords would cut
    out, _ = resample(s, plate_polyline(s, pts), 0.5, 1e-3)
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    s_out = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(out.points, axis=0), axis=1))])
    assert _chord_errors(pts, cum, s_out).max() <= 1e-3
    assert len(out.points) > 3


def test_closed_loop_drops_the_repeated_end():
    s = cylinder()
    phi = np.linspace(0, 2 * np.pi, 2001)
    pts = np.stack([0.3 * np.cos(phi), 0.3 * np.sin(phi), np.zeros_like(phi)], axis=1)
    pts[-1] = pts[0]
    out, closed = resample(s, on_surface(s, pts), 0.01, 1e-3)
    assert closed and np.linalg.norm(out.points[-1] - out.points[0]) > 0.005


def test_frames_orthonormal_and_normal_on_cylinder():
    r = 0.3
    s = cylinder(r)
    phi = np.linspace(0, 2 * np.pi, 7201)[:-1]  # dense, so consecutive points share a face
    pts = np.stack([r * np.cos(phi), r * np.sin(phi), 0.1 + 0.05 * phi], axis=1)  # a helix
    curve, closed = resample(s, on_surface(s, pts), 0.01, 1e-4)
    T = task_frames(s, curve, closed)
    R = T[:, :3, :3]
    assert np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(R) - 1).max() < 1e-12
    radial = curve.points.copy()
    radial[:, 2] = 0
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", R[:, :, 2], radial), -1, 1))).max() < 0.1
    # normal curvature of a helix of angle β to the hoop direction: -cos²β / r
    curv = course_curvature(T, closed, None)
    beta = np.arctan(0.05 / r)
    inner = slice(10, -10)
    assert np.allclose(curv.normal[inner], -np.cos(beta) ** 2 / r, rtol=0.02)
    assert np.abs(curv.geodesic[inner]).max() < 0.05  # a helix is a geodesic of the cylinder


@given(st.floats(-0.4, 0.4), st.floats(0.2, 0.8))
@settings(max_examples=20, deadline=None)
def test_reversed_course_is_the_same_course_laid_the_other_way(slope, y):
    s = plate()
    pts = np.array([[0.1, y, 0], [0.9, y + slope, 0]])
    curve, closed = resample(s, plate_polyline(s, pts), 0.01, 1e-4)
    T = task_frames(s, curve, closed)
    R = reversed_course(T)
    back, _ = resample(s, plate_polyline(s, pts[::-1]), 0.01, 1e-4)
    assert np.allclose(R[:, :3, 3], T[::-1, :3, 3], atol=1e-12)  # the same points, the other way
    assert np.allclose(R[:, :3, 2], T[::-1, :3, 2]) and np.allclose(R[:, :3, 0], -T[::-1, :3, 0])
    assert np.abs(np.linalg.det(R[:, :3, :3]) - 1).max() < 1e-12
    # X points along the travel: as the frames of the course traced from its other end
    assert np.allclose(R[1:-1, :3, 0], task_frames(s, back, closed)[1:-1, :3, 0], atol=1e-6)
    assert np.array_equal(reversed_course(R), T)


def test_angle_deviation_signed_about_normal():
    s = plate()
    pts = np.array([[0.1, 0.5, 0], [0.9, 0.5, 0]])
    curve, closed = resample(s, plate_polyline(s, pts), 0.01, 1e-4)
    T = task_frames(s, curve, closed)
    a = np.radians(10)
    dev = course_curvature(T, closed, np.array([np.cos(a), np.sin(a), 0.0])).angle_deviation
    assert np.allclose(dev, -a, atol=1e-12)


def test_ply_coverage_gap_and_overlap():
    s = plate()
    width, spacing = 0.1, 0.01

    def course(y):
        pts = np.array([[0.0, y, 0], [1.0, y, 0]])
        c, closed = resample(s, plate_polyline(s, pts), spacing, 1e-4)
        return task_frames(s, c, closed)

    centres, areas = s.mesh.triangles_center, s.mesh.area_faces
    exact = ply_coverage([course(0.05 + k * width) for k in range(10)], width, spacing, centres, areas)
    assert exact.coverage > 0.99 and exact.max_gap < 1e-3 and exact.max_overlap < 1e-3
    gappy = ply_coverage([course(0.05), course(0.17)], width, spacing, centres, areas)
    assert gappy.max_gap == pytest.approx(0.02, abs=1e-3) and gappy.coverage < 0.25
    overlapping = ply_coverage([course(0.05), course(0.12)], width, spacing, centres, areas)
    assert overlapping.max_overlap == pytest.approx(0.03, abs=1e-3)
