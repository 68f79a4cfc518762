"""``fp-graph --plot``: the seed's Fig. 5 view — task index × positioner angle, coloured by node
status, one panel per IK branch (2-axis positioners: a few slices of the first axis)."""

import io

import numpy as np

from fpcell.graph.artefact import GraphArtefact
from fpcell.io.atomic import write_bytes_atomic
from fpcell.plotting import pyplot

COLOURS = {"OK": "#2ca02c", "NO_IK": "#dddddd", "JOINT_LIMIT": "#ff7f0e", "SINGULAR": "#9467bd",
           "COLLISION": "#d62728", "UNCHECKED": "#98df8a"}
MAX_SLICES = 3


def plot_status(art: GraphArtefact, out_file, course: int = 0) -> None:
    """Write a PNG of the status map of one course (default the first)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    plt = pyplot()
    c = art.courses[course]
    shape = tuple(int(v) for v in art.grid_shape)
    grid = art.grid.reshape(shape + (len(shape),))
    status = c.status.reshape((len(c.path_index),) + shape + (c.status.shape[2],))
    if len(shape) == 1:
        slices = [(None, status, np.degrees(grid[:, 0]))]
    else:  # a few tilt values, full turn of the last axis
        picks = np.unique(np.linspace(0, shape[0] - 1, MAX_SLICES).round().astype(int))
        slices = [(np.degrees(grid[p, 0, 0]), status[:, p], np.degrees(grid[p, :, 1])) for p in picks]
    branches = status.shape[-1]
    cmap = ListedColormap([COLOURS[n] for n in art.status_names])
    fig, axes = plt.subplots(len(slices), branches, figsize=(2.0 * branches + 1, 2.6 * len(slices) + 0.8),
                             squeeze=False, sharex=True, sharey=True, dpi=100)
    for r, (tilt, st, angles) in enumerate(slices):
        for b in range(branches):
            ax = axes[r, b]
            ax.imshow(st[..., b].T, origin="lower", aspect="auto", cmap=cmap, vmin=-0.5,
                      vmax=len(art.status_names) - 0.5, interpolation="nearest",
                      extent=(0, st.shape[0], angles[0], angles[-1]))
            title = f"branch {b}" + (f", axis 1 = {tilt:.0f}°" if tilt is not None else "")
            ax.set_title(title, fontsize=8)
            if r == len(slices) - 1:
                ax.set_xlabel("task point")
            if b == 0:
                ax.set_ylabel("positioner angle (deg)")
    handles = [Patch(color=COLOURS[n], label=n) for n in art.status_names]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8)
    fig.suptitle(f"{c.course_id}: node status", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_bytes_atomic(out_file, buf.getvalue())
