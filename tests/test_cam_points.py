"""Smooth courses (fitted within tolerance, equal steps), task frames and curvature analytics on
surfaces with known answers."""

import numpy as np
import pytest
import trimesh
from hypothesis import example, given, settings, strategies as st

from fpcell.cam.analytics import course_curvature, ply_coverage
from fpcell.cam.frames import reversed_course
from fpcell.cam.smoothing import frame_noise, smooth_course
from fpcell.cam.surface import Surface, SurfaceCurve

FIT, FIT_ANGLE, BANDWIDTH = 2e-4, np.radians(0.3), 0.08  # the default fit tolerances and bandwidth


def frames_of(surface, curve, spacing=0.01, chord=1e-4, fit=FIT, angle=FIT_ANGLE, bandwidth=BANDWIDTH):
    return smooth_course(surface, curve, spacing, chord, fit, angle, bandwidth)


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
def test_straight_course_in_equal_steps(angle, spacing):
    s = plate()
    d = np.array([np.cos(angle), np.sin(angle), 0.0])
    p0 = np.array([0.5, 0.5, 0.0]) - 0.4 * d
    pts = np.array([p0, p0 + 0.8 * d])
    T, closed = frames_of(s, plate_polyline(s, pts), spacing)
    assert not closed
    steps = np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1)
    assert np.allclose(steps, steps[0], rtol=1e-6) and steps[0] <= spacing * (1 + 1e-6)
    assert np.allclose(T[[0, -1], :3, 3], pts[[0, -1]], atol=1e-9)  # a line fits itself
    assert np.allclose(T[:, :3, 2], [0, 0, 1], atol=1e-9) and np.allclose(T[:, :3, 0], d, atol=1e-9)


def test_chord_tolerance_shrinks_every_step():
    s = plate()
    phi = np.linspace(0.0, np.pi, 400)
    arc = np.stack([0.5 + 0.2 * np.cos(phi), 0.3 + 0.2 * np.sin(phi), np.zeros_like(phi)], axis=1)
    coarse, _ = frames_of(s, on_surface(s, arc), spacing=0.05, chord=1.0)
    fine, _ = frames_of(s, on_surface(s, arc), spacing=0.05, chord=2e-4)
    chord = np.linalg.norm(np.diff(fine[:, :3, 3], axis=0), axis=1)
    assert np.allclose(chord, chord[0], rtol=1e-3)  # still equal steps, all shorter
    assert len(coarse) == 14 and len(fine) > len(coarse)
    assert chord[0] ** 2 / (8 * 0.2) <= 2e-4  # the sagitta of a step on the 0.2 m arc


def test_closed_loop_in_equal_steps_without_the_repeated_end():
    s = cylinder()
    phi = np.linspace(0, 2 * np.pi, 2001)
    pts = np.stack([0.3 * np.cos(phi), 0.3 * np.sin(phi), np.zeros_like(phi)], axis=1)
    pts[-1] = pts[0]
    T, closed = frames_of(s, on_surface(s, pts))
    p = T[:, :3, 3]
    steps = np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1)  # the closing step too
    assert closed and np.allclose(steps, steps.mean(), rtol=1e-3) and steps.max() <= 0.01
    assert frame_noise(T, closed) < np.radians(0.001)


def test_helix_on_a_facetted_cylinder_comes_out_smooth():
    """A helix traced on a 256-facet cylinder (its points on the flat facets, up to 0.09 mm inside
    the true surface): the fitted course lies within the fit tolerance of the true cylinder, its
    normals are radial, its frames turn uniformly (frame noise tiny, far below the facet trace's),
    and its curvatures are the helix's."""
    r = 0.3
    s = cylinder(r)
    phi = np.linspace(0, 2 * np.pi, 7201)[:-1]
    helix = np.stack([r * np.cos(phi), r * np.sin(phi), 0.1 + 0.05 * phi], axis=1)
    trace = on_surface(s, helix)  # projected onto the facets
    trace = SurfaceCurve(trimesh.proximity.closest_point(s.mesh, helix)[0], trace.faces)
    T, closed = frames_of(s, trace)
    R = T[:, :3, :3]
    assert np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(R) - 1).max() < 1e-12
    p = T[:, :3, 3]
    assert np.abs(np.linalg.norm(p[:, :2], axis=1) - r).max() <= FIT + 1e-4  # facets: 0.09 mm sagitta
    radial = p.copy()
    radial[:, 2] = 0
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", R[:, :, 2], radial), -1, 1))).max() < 0.35
    inner = slice(10, -10)
    assert np.degrees(frame_noise(T[inner], False)) < 0.01
    raw = np.zeros((len(helix), 4, 4))  # the facet trace's own frames: normals and chords of the facets
    raw[:, :3, 2] = s.face_normals_at(trace.faces)
    raw[:-1, :3, 0] = np.diff(trace.points, axis=0)
    raw[-1, :3, 0] = raw[-2, :3, 0]
    raw[:, :3, 0] /= np.linalg.norm(raw[:, :3, 0], axis=1, keepdims=True)
    raw[:, :3, 1] = np.cross(raw[:, :3, 2], raw[:, :3, 0])
    raw[:, :3, 1] /= np.linalg.norm(raw[:, :3, 1], axis=1, keepdims=True)
    raw[:, :3, 0] = np.cross(raw[:, :3, 1], raw[:, :3, 2])  # a rotation: X made normal to the facet's normal
    assert frame_noise(T[inner], False) < 0.1 * frame_noise(raw, False)
    # normal curvature of a helix of angle β to the hoop direction: -cos²β / r
    curv = course_curvature(T, closed, None)
    beta = np.arctan(0.05 / r)
    assert np.allclose(curv.normal[inner], -np.cos(beta) ** 2 / r, rtol=0.01)
    assert np.abs(curv.geodesic[inner]).max() < 0.05  # a helix is a geodesic of the cylinder


def test_planted_noise_is_smoothed_within_the_tolerance():
    s = plate()
    x = np.linspace(0.1, 0.9, 801)
    noise = 1.5e-4 * (-1.0) ** np.arange(len(x))  # a ±0.15 mm sawtooth across a straight course
    pts = np.stack([x, 0.5 + noise, np.zeros_like(x)], axis=1)
    T, _ = frames_of(s, on_surface(s, pts))
    assert np.abs(T[:, 1, 3] - 0.5).max() < 1e-5  # through the middle: the line itself
    assert np.degrees(np.abs(np.arcsin(T[:, 1, 0])).max()) < 0.01  # and along it
    T, _ = frames_of(s, on_surface(s, pts), fit=5e-5)  # a tolerance below the noise must follow it
    assert np.abs(T[:, 1, 3] - 0.5).max() > 5e-5


def test_smoothing_is_local_a_tight_bend_does_not_stop_it_elsewhere():
    """A straight course that turns through a 30 mm radius bend, with a 0.1 mm, 40 mm-wavelength
    wobble planted along it: the fit follows the bend within the tolerance and still takes the
    wobble out of the straight part (one smoothing weight for the whole course, held back by the
    bend, leaves 72 µm and 0.6° of it)."""
    s = plate()
    r, step = 0.03, 5e-4
    straight = np.arange(0.1, 0.5, step)
    arc = np.linspace(0.0, np.pi / 2, int(np.pi / 2 * r / step))[1:]
    up = np.arange(0.3 + r, 0.8, step)[1:]
    centre = np.array([0.5, 0.3 + r])
    pts = np.concatenate([np.stack([straight, np.full_like(straight, 0.3)], 1),
                          centre + r * np.stack([np.sin(arc), -np.cos(arc)], 1),
                          np.stack([np.full_like(up, 0.5 + r), up], 1)])
    exact = pts.copy()
    along = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    normal = np.gradient(pts, axis=0)[:, ::-1] * [-1.0, 1.0]
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    pts = pts + 1e-4 * np.sin(2 * np.pi * along / 0.04)[:, None] * normal
    T, _ = frames_of(s, on_surface(s, np.column_stack([pts, np.zeros(len(pts))])))
    p = T[:, :2, 3]
    a, ab = exact[:-1], np.diff(exact, axis=0)  # distance to the exact polyline's segments
    u = np.clip(np.einsum("pnd,nd->pn", p[:, None] - a, ab) / np.einsum("nd,nd->n", ab, ab), 0, 1)
    dist = np.linalg.norm(p[:, None] - (a + u[..., None] * ab), axis=2).min(axis=1)
    assert dist.max() <= FIT + 1e-4 + 1e-5  # the tolerance from the wobbled trace, the wobble
    far = (p[:, 0] > 0.14) & (p[:, 0] < 0.32)  # ≥ 2.3 bandwidths before the bend, away from the start
    x, y = p[far, 0], p[far, 1]
    heading = np.degrees(np.arctan2(T[far, 1, 0], T[far, 0, 0]))
    wobble = y - np.polyval(np.polyfit(x, y, 3), x)  # what is left of it beside the slow pull of the bend
    assert far.sum() > 30 and np.abs(wobble).max() < 5e-6  # one weight for the course: 72 µm
    assert np.abs(heading - np.polyval(np.polyfit(x, heading, 3), x)).max() < 0.01  # one weight: 0.62°


@given(st.floats(-0.4, 0.4), st.floats(0.2, 0.8))
@example(-0.23529478218312716, 0.5)  # its smoothing system failed Cholesky by rounding
@settings(max_examples=20, deadline=None)
def test_reversed_course_is_the_same_course_laid_the_other_way(slope, y):
    s = plate()
    pts = np.array([[0.1, y, 0], [0.9, y + slope, 0]])
    T, closed = frames_of(s, plate_polyline(s, pts))
    R = reversed_course(T)
    back, _ = frames_of(s, plate_polyline(s, pts[::-1]))
    assert np.allclose(R[:, :3, 3], T[::-1, :3, 3], atol=1e-12)  # the same points, the other way
    assert np.allclose(R[:, :3, 2], T[::-1, :3, 2]) and np.allclose(R[:, :3, 0], -T[::-1, :3, 0])
    assert np.abs(np.linalg.det(R[:, :3, :3]) - 1).max() < 1e-12
    # X points along the travel: as the frames of the course traced from its other end
    assert np.allclose(R[:, :3, 0], back[:, :3, 0], atol=1e-6)
    assert np.allclose(R[:, :3, 3], back[:, :3, 3], atol=1e-6)
    assert np.array_equal(reversed_course(R), T)


def test_angle_deviation_signed_about_normal():
    s = plate()
    pts = np.array([[0.1, 0.5, 0], [0.9, 0.5, 0]])
    T, closed = frames_of(s, plate_polyline(s, pts))
    a = np.radians(10)
    dev = course_curvature(T, closed, np.array([np.cos(a), np.sin(a), 0.0])).angle_deviation
    assert np.allclose(dev, -a, atol=1e-12)


def test_ply_coverage_gap_and_overlap():
    s = plate()
    width, spacing = 0.1, 0.01

    def course(y):
        pts = np.array([[0.0, y, 0], [1.0, y, 0]])
        return frames_of(s, plate_polyline(s, pts), spacing)[0]

    centres, areas = s.mesh.triangles_center, s.mesh.area_faces
    exact = ply_coverage([course(0.05 + k * width) for k in range(10)], width, spacing, centres, areas)
    assert exact.coverage > 0.99 and exact.max_gap < 1e-3 and exact.max_overlap < 1e-3
    gappy = ply_coverage([course(0.05), course(0.17)], width, spacing, centres, areas)
    assert gappy.max_gap == pytest.approx(0.02, abs=1e-3) and gappy.coverage < 0.25
    overlapping = ply_coverage([course(0.05), course(0.12)], width, spacing, centres, areas)
    assert overlapping.max_overlap == pytest.approx(0.03, abs=1e-3)
