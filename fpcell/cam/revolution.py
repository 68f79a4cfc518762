"""Methods ``helix`` and ``hoop`` on a surface of revolution (docs/path.md): axis, radius profile,
cylindrical section, and the courses traced as geodesics.

Axis: ``ply.axis`` where given; otherwise the principal axis of the surface's area second
moment (thin-shell inertia) through its area centroid whose moment differs from the other two,
signed so that its largest component is positive. The part is accepted as a surface of
revolution if, turned about the axis by 1, 2 and 3 rad, it stays within 1 % of its largest
radius of itself. Axial positions z are measured along the axis from its origin; phases about
the axis (right-handed) from the rosette reference, or the rosette normal when the reference
runs along the axis.

Helix: a course is one geodesic circuit. It starts in the middle of the cylindrical section at
winding angle α from the axis and is traced straight on the surface: on the cylinder it is a
helix at constant α; on a dome it turns around by itself where Clairaut's relation
r·sin α = R·sin α reaches r = R·sin α (geodesic turnaround: no friction-limited deviation from
the geodesic is modelled). It ends where it comes back to its start plane after turning on both
domes. A dome with an opening wider than R·sin α stops the course at the opening's edge (the
course is returned as traced); on a closed mesh the course passes the pole region as traced.

Hoop: one close-pitched helix over the cylinder, pitch = course width, starting at phase 0
at ``start_m`` and ending exactly on the end plane at ``end_m``. It is traced by unfolding alone
(``crease=0``): the faceted cylinder is developable, so that is exact there, whereas smooth
normals at the cylinder's ends are blended with the domes' and would bend a near-circumferential
path (Clairaut: near 90° a tiny apparent change of radius turns it a lot). On a faceted cylinder
the pitch is the polygon's perimeter / tan α, a little under the width (0.02 % for 96 facets).
Metres, radians.
"""

from dataclasses import dataclass

import numpy as np
import trimesh

from fpcell.cam.config import PlyConfig
from fpcell.cam.surface import Surface, SurfaceCurve
from fpcell.cam.trace import tracer
from fpcell.core.errors import ConfigError

REVOLUTION_TOLERANCE = 0.01   # largest self-distance of the turned surface, × the largest radius
CYLINDER_TOLERANCE = 1e-3     # radius variation still counted as cylindrical, × the largest radius
PLANE_TOLERANCE = 1e-9        # m: a point this close to a course's start plane is on it
CHECK_VERTICES = 400          # vertices turned about the axis for the revolution check
CHECK_ANGLES = (1.0, 2.0, 3.0)  # rad: no rational multiple of π, so no mesh symmetry passes by accident


@dataclass(frozen=True)
class Revolution:
    """A surface of revolution: axis ``origin`` (3,) m and unit ``direction`` (3,), unit
    ``reference`` (3,) ⊥ direction (phase 0), radius ``profile`` (k, 2) [z, r] m (largest radius
    per axial slice), and the cylindrical section ``cylinder`` (z0, z1) m of radius ``radius`` m."""

    origin: np.ndarray
    direction: np.ndarray
    reference: np.ndarray
    profile: np.ndarray
    radius: float
    cylinder: tuple[float, float]

    def axial(self, points: np.ndarray) -> np.ndarray:
        """Axial positions z (n,) m of points (n, 3)."""
        return (points - self.origin) @ self.direction

    def ring_point(self, z: float, phase: float) -> np.ndarray:
        """Point (3,) m at axial position ``z``, ``phase`` rad and the cylinder radius."""
        side = np.cross(self.direction, self.reference)
        return (self.origin + z * self.direction
                + self.radius * (np.cos(phase) * self.reference + np.sin(phase) * side))


def revolution(surface: Surface, ply: PlyConfig) -> Revolution:
    """The ply's axis (given or detected), checked, with the radius profile and cylindrical section."""
    mesh = surface.mesh
    origin, direction = _principal_axis(mesh)
    given = ply.axis.origin is not None or ply.axis.direction is not None
    origin = origin if ply.axis.origin is None else np.asarray(ply.axis.origin, float)
    direction = direction if ply.axis.direction is None else np.asarray(ply.axis.direction, float)
    vertices = mesh.vertices[np.unique(mesh.faces)]
    z = (vertices - origin) @ direction
    r = np.linalg.norm(vertices - origin - z[:, None] * direction, axis=1)
    r_max = float(r.max())
    error = _revolution_error(mesh, vertices, origin, direction)
    if error > REVOLUTION_TOLERANCE * r_max:
        fix = "check axis: {origin_m, direction}" if given else "give the part's axis as axis: {origin_m, direction}"
        raise ConfigError(f"path.plies[{ply.name}]: the part is not a surface of revolution about the axis "
                          f"through {np.round(origin, 4).tolist()} m along {np.round(direction, 4).tolist()} "
                          f"(turned about it, the surface moves by {error * 1e3:.1f} mm, more than "
                          f"{REVOLUTION_TOLERANCE * r_max * 1e3:.1f} mm); {fix}, or lay this ply with another method")
    profile, (z0, z1), radius = _profile(z, r, float(mesh.edges_unique_length.mean()))
    return Revolution(origin, direction, _phase_reference(ply, direction), profile, radius, (z0, z1))


def helix_courses(surface: Surface, ply: PlyConfig, width: float) -> list[SurfaceCurve]:
    """Geodesic circuits at winding angle ``ply.angle``: ``ply.circuits`` of them (0 = as many as
    cover the cylinder, ⌈2πR·cos α / width⌉), started at phases ``start_phase + k·2π/circuits``."""
    rev = revolution(surface, ply)
    alpha = ply.angle
    count = ply.circuits or int(np.ceil(2 * np.pi * rev.radius * np.cos(alpha) / width))
    z_start = 0.5 * sum(rev.cylinder)
    cap = 2 * (rev.cylinder[1] - rev.cylinder[0]) / np.cos(alpha) + 10 * np.linalg.norm(surface.mesh.extents)

    def back_home(points: np.ndarray) -> np.ndarray:
        """True at the point that crosses the start plane for the second time (points on the
        plane, like the start, count on neither side)."""
        dz = rev.axial(points) - z_start
        off = np.flatnonzero(np.abs(dz) > PLANE_TOLERANCE)
        flips = off[1:][np.sign(dz[off[1:]]) != np.sign(dz[off[:-1]])]
        mask = np.zeros(len(points), bool)
        mask[flips[1:2]] = True
        return mask

    courses = []
    for k in range(count):
        face, point = _on_surface(surface, rev.ring_point(z_start, ply.start_phase + 2 * np.pi * k / count))
        curve = tracer(surface).trace(face, point, _winding(rev, point, alpha), cap, stop=back_home)
        courses.append(_clip(rev, curve, z_start) if back_home(curve.points)[-1] else curve)
    return courses


def hoop_courses(surface: Surface, ply: PlyConfig, width: float) -> list[SurfaceCurve]:
    """One helix of pitch ``width`` m (winding angle atan(2πR / width), handed by the sign of
    ``ply.angle``) from axial position ``ply.start`` to ``ply.end`` (default: the cylinder ends)."""
    rev = revolution(surface, ply)
    z0, z1 = rev.cylinder
    if z1 - z0 < width:
        raise ConfigError(f"path.plies[{ply.name}]: a hoop ply needs a cylindrical section at least one course "
                          f"width ({width * 1e3:.4g} mm) long, and the part has none (its largest radius, "
                          f"{rev.radius * 1e3:.4g} mm, holds over {(z1 - z0) * 1e3:.1f} mm along the axis); lay "
                          "this ply with another method")
    start = z0 if ply.start is None else float(ply.start)
    end = z1 if ply.end is None else float(ply.end)
    slack = CYLINDER_TOLERANCE * rev.radius
    for key, z in (("start_m", start), ("end_m", end)):
        if not z0 - slack <= z <= z1 + slack:
            raise ConfigError(f"path.plies[{ply.name}]: {key} = {z:.4g} m is outside the cylindrical section "
                              f"[{z0:.4g}, {z1:.4g}] m (along the axis from its origin); hoops are laid on "
                              "the cylinder")
    if abs(end - start) <= slack:
        raise ConfigError(f"path.plies[{ply.name}]: start_m and end_m are equal ({start:.4g} m); give the "
                          "axial range to cover")
    ahead = np.sign(end - start)
    alpha = np.arctan2(2 * np.pi * rev.radius, width) * (-1.0 if ply.angle < 0 else 1.0)
    face, point = _on_surface(surface, rev.ring_point(start, 0.0))
    tangent = _winding(rev, point, alpha, ahead)
    cap = abs(end - start) / np.cos(alpha) + np.linalg.norm(surface.mesh.extents)

    def past_end(points: np.ndarray) -> np.ndarray:
        return ahead * (rev.axial(points) - end) >= 0.0

    curve = tracer(surface, crease=0.0).trace(face, point, tangent, cap, stop=past_end)
    return [_clip(rev, curve, end) if past_end(curve.points[-1:])[0] else curve]


def _principal_axis(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """Area centroid (3,) and the principal axis (3,) of the area second moment whose moment is
    the odd one out, its largest component made positive."""
    tri, area = mesh.triangles, mesh.area_faces
    centroid = area @ tri.mean(axis=1) / area.sum()
    rel = tri - centroid
    corner_sum = rel.sum(axis=1)
    # ∫ x xᵀ dA over a triangle = A/12 · (Σ vᵢvᵢᵀ + (Σ vᵢ)(Σ vᵢ)ᵀ)
    moment = (np.einsum("f,fki,fkj->ij", area, rel, rel)
              + np.einsum("f,fi,fj->ij", area, corner_sum, corner_sum)) / 12.0
    values, vectors = np.linalg.eigh(moment)
    axis = vectors[:, 0] if values[1] - values[0] > values[2] - values[1] else vectors[:, 2]
    return centroid, axis * np.sign(axis[np.argmax(np.abs(axis))])


def _revolution_error(mesh: trimesh.Trimesh, vertices: np.ndarray, origin: np.ndarray,
                      direction: np.ndarray) -> float:
    """Largest distance (m) of sample ``vertices`` (V, 3), turned about the axis, from the surface."""
    step = max(1, len(vertices) // CHECK_VERTICES)
    sample = vertices[::step] - origin
    turned = [trimesh.transformations.rotation_matrix(a, direction)[:3, :3] for a in CHECK_ANGLES]
    points = np.concatenate([sample @ rot.T for rot in turned]) + origin
    return float(trimesh.proximity.closest_point(mesh, points)[1].max())


def _profile(z: np.ndarray, r: np.ndarray, slice_width: float) -> tuple[np.ndarray, tuple[float, float], float]:
    """Radius profile (k, 2) [z, r] m — per axial slice of ``slice_width`` m, the vertex of
    largest radius (empty slices left out) — from vertex positions z, r (V,), and the cylindrical
    section: the longest run of slices at the largest radius (within CYLINDER_TOLERANCE), as the
    (z0, z1) m span and mean radius of its vertices at that radius."""
    slices = ((z - z.min()) / slice_width).astype(int)
    order = np.lexsort((r, slices))
    top = order[np.flatnonzero(np.diff(np.append(slices[order], -1)))]   # largest r per slice
    profile = np.column_stack([z[top], r[top]])
    tol = CYLINDER_TOLERANCE * r.max()
    edges = np.flatnonzero(np.diff(np.concatenate([[0], (r[top] >= r.max() - tol).astype(int), [0]])))
    runs = edges.reshape(-1, 2)                                        # [first, past-last) in `top`
    first, last = runs[np.argmax(runs[:, 1] - runs[:, 0])]
    on = np.isin(slices, slices[top[first:last]]) & (r >= r.max() - tol)
    return profile, (float(z[on].min()), float(z[on].max())), float(r[on].mean())


def _phase_reference(ply: PlyConfig, direction: np.ndarray) -> np.ndarray:
    """Unit (3,) ⊥ the axis: whichever of the rosette reference and normal is more across it."""
    sides = [v - (v @ direction) * direction for v in (ply.rosette.reference, ply.rosette.normal)]
    side = max(sides, key=np.linalg.norm)
    return side / np.linalg.norm(side)


def _on_surface(surface: Surface, point: np.ndarray) -> tuple[int, np.ndarray]:
    """The triangle and point (3,) of the surface closest to ``point`` (3,)."""
    closest, _, faces = trimesh.proximity.closest_point(surface.mesh, point[None])
    return int(faces[0]), closest[0]


def _winding(rev: Revolution, point: np.ndarray, alpha: float, ahead: float = 1.0) -> np.ndarray:
    """Unit tangent (3,) at ``point`` of the surface of revolution at ``alpha`` rad from the axis,
    going along ``ahead`` (±1) × the axis and turning right-handed about it for α > 0."""
    radial = point - rev.origin - rev.axial(point[None])[0] * rev.direction
    around = np.cross(rev.direction, radial / np.linalg.norm(radial))
    return ahead * np.cos(alpha) * rev.direction + np.sin(alpha) * around


def _clip(rev: Revolution, curve: SurfaceCurve, z: float) -> SurfaceCurve:
    """The curve with its last segment cut exactly at the plane at axial position ``z``."""
    a, b = rev.axial(curve.points[-2:])
    lam = (z - a) / (b - a)
    points = curve.points.copy()
    points[-1] = points[-2] + lam * (points[-1] - points[-2])
    faces = curve.faces.copy()
    faces[-1] = faces[-2]
    return SurfaceCurve(points, faces)
