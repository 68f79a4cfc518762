"""Collision shapes of a cell, in the frame of the body that carries them."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fpcell.core.fields import Fields

SHAPE_KINDS = ("box", "cylinder", "sphere", "mesh")


@dataclass(frozen=True)
class Shape:
    """A primitive or mesh.

    ``size`` by kind (metres): box (x, y, z) full edge lengths; cylinder (radius, length) about
    local Z, centred; sphere (radius,); mesh (scale,) applied to the file's coordinates.
    ``T_parent_shape`` (4, 4) places the shape's centre in the carrying frame.
    """

    name: str
    kind: str
    size: tuple[float, ...]
    T_parent_shape: np.ndarray
    mesh_file: Path | None = None


def read_shape(f: Fields, base_dir: Path) -> Shape:
    """Read one shape mapping of a cell file (see docs/cell-format.md)."""
    name = f.string("name")
    kinds = [k for k in SHAPE_KINDS if f.has(k)]
    if len(kinds) != 1:
        f.fail(f"expected exactly one of {', '.join(SHAPE_KINDS)}, got {len(kinds)}")
    kind = kinds[0]
    g = f.sub(kind)
    mesh_file = None
    if kind == "box":
        size = tuple(g.vector("size_m", 3))
        if min(size) <= 0:
            g.fail(f"expected positive edge lengths, got {list(size)}", "size_m")
    elif kind == "cylinder":
        size = (g.number("radius_m", positive=True), g.number("length_m", positive=True))
    elif kind == "sphere":
        size = (g.number("radius_m", positive=True),)
    else:
        mesh_file = base_dir / g.string("file")
        if not mesh_file.is_file():
            g.fail(f"file {mesh_file} not found", "file")
        size = (g.number("scale", 1.0, positive=True),)
    g.done()
    T = f.pose("pose", None)
    f.done()
    return Shape(name, kind, size, T, mesh_file)
