"""The lay-up surface: the part mesh (or the region of it that takes plies) with smooth normals.

Points on the surface are given as (face index, point) pairs so that normals can be
interpolated from the vertex normals without a nearest-point search. Metres, part frame.
"""

from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass(frozen=True)
class SurfaceCurve:
    """A polyline on the surface: ``points`` (n, 3) m in the part frame, ``faces`` (n,) index of
    a triangle of the surface containing each point. Generators also keep ``faces[i]`` the
    triangle that holds the whole segment i → i + 1 (the last repeats the one before)."""

    points: np.ndarray
    faces: np.ndarray

    def __post_init__(self):
        if self.points.ndim != 2 or self.points.shape[1] != 3 or len(self.faces) != len(self.points):
            raise ValueError("a SurfaceCurve needs points (n, 3) and faces (n,)")

    @property
    def length(self) -> float:
        """Polyline length in m."""
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())

    def reversed(self) -> "SurfaceCurve":
        """The curve run backwards, keeping ``faces[i]`` the triangle of segment i → i + 1."""
        faces = self.faces[:-1][::-1]
        return SurfaceCurve(self.points[::-1].copy(), np.append(faces, faces[-1]))


@dataclass(frozen=True, eq=False)
class Surface:
    """A triangle mesh in metres with outward unit ``vertex_normals`` (V, 3), angle-weighted over
    the surface's own faces only (so a region's normals are not blended with cut-off faces)."""

    mesh: trimesh.Trimesh
    vertex_normals: np.ndarray

    @classmethod
    def from_mesh(cls, mesh: trimesh.Trimesh, region_normal: np.ndarray | None = None,
                  region_angles: tuple[float, float] = (0.0, np.pi)) -> "Surface":
        """The faces whose normal makes an angle within ``region_angles`` (min, max) rad with
        ``region_normal`` (3,): e.g. (0, 60°) from +Z is the top of a mold block, (80°, 100°)
        the side wall of a plate; no normal = the whole mesh."""
        if region_normal is not None and (region_angles[0] > 0.0 or region_angles[1] < np.pi):
            n = np.asarray(region_normal, float) / np.linalg.norm(region_normal)
            angle = np.arccos(np.clip(mesh.face_normals @ n, -1.0, 1.0))
            keep = (angle >= region_angles[0]) & (angle <= region_angles[1])
            mesh = mesh.submesh([np.flatnonzero(keep)], append=True, repair=False)
        mesh = trimesh.Trimesh(mesh.vertices.copy(), mesh.faces.copy(), process=False)
        return cls(mesh, _angle_weighted_normals(mesh))

    @property
    def n_faces(self) -> int:
        return len(self.mesh.faces)

    def barycentric(self, faces: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Barycentric coordinates (n, 3) of points (n, 3) in the given triangles (n,)."""
        tri = self.mesh.triangles[faces]
        return trimesh.triangles.points_to_barycentric(tri, points)

    def normals_at(self, faces: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Smooth outward unit normals (n, 3) at points on the given faces (barycentric blend of
        vertex normals)."""
        bary = np.clip(self.barycentric(faces, points), 0.0, None)
        bary /= bary.sum(axis=1, keepdims=True)
        n = np.einsum("nk,nkd->nd", bary, self.vertex_normals[self.mesh.faces[faces]])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def face_normals_at(self, faces: np.ndarray) -> np.ndarray:
        """Flat face normals (n, 3) of the given faces."""
        return self.mesh.face_normals[faces]


def _angle_weighted_normals(mesh: trimesh.Trimesh) -> np.ndarray:
    """Vertex normals weighted by each face's corner angle (robust on uneven triangulations)."""
    angles = mesh.face_angles  # (F, 3) rad
    acc = np.zeros((len(mesh.vertices), 3))
    for k in range(3):
        np.add.at(acc, mesh.faces[:, k], mesh.face_normals * angles[:, k:k + 1])
    norm = np.linalg.norm(acc, axis=1, keepdims=True)
    return acc / np.where(norm > 0, norm, 1.0)
