"""``fp-plan --plot``: joint positions and velocities against time with their limits, and the
chosen positioner path over the graph's status map (first course)."""

import io

import numpy as np

from fpcell.cell.model import Cell
from fpcell.graph.artefact import GraphArtefact
from fpcell.graph.plot import COLOURS
from fpcell.io import TrajectoryArtefact
from fpcell.io.atomic import write_bytes_atomic
from fpcell.plotting import pyplot


def plot_plan(art: TrajectoryArtefact, cell: Cell, graph: GraphArtefact, out_file) -> None:
    from matplotlib.colors import ListedColormap

    plt = pyplot()
    sel = art.course == 0
    t, q = art.knots.t[sel], art.knots.q[sel]
    t = t - t[0]
    v = np.diff(q, axis=0) / np.diff(t)[:, None]
    names = art.joint_names
    lim_lo = np.concatenate([cell.robot.limits.lower, cell.positioner.limits.lower])
    lim_hi = np.concatenate([cell.robot.limits.upper, cell.positioner.limits.upper])
    vmax = np.concatenate([cell.robot.limits.velocity, cell.positioner.limits.velocity])
    fig, axes = plt.subplots(len(names), 2, figsize=(12, 1.6 * len(names) + 3), sharex="col", dpi=100)
    for j, name in enumerate(names):
        ax = axes[j, 0]
        ax.plot(t, np.degrees(q[:, j]), lw=1)
        for bound in (lim_lo[j], lim_hi[j]):
            if np.isfinite(bound):
                ax.axhline(np.degrees(bound), color="r", lw=0.7, ls="--")
        ax.set_ylabel(f"{name}\n(deg)", fontsize=8)
        ax = axes[j, 1]
        ax.step(t[1:], np.degrees(v[:, j]), where="pre", lw=1)
        for s in (-1, 1):
            ax.axhline(s * np.degrees(vmax[j]), color="r", lw=0.7, ls="--")
        ax.set_ylabel("deg/s", fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    axes[-1, 1].set_xlabel("time (s)")
    fig.suptitle(f"{art.course_ids[0]}: {t[-1]:.3f} s ({art.envelope.summary['algorithm']})", fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    # the chosen path over the status map of its branch (1-axis: task index × positioner angle)
    backwards = art.envelope.summary["courses"][0].get("reversed", False)
    course = next(c for c in graph.courses if c.course_id == art.course_ids[0] and c.reversed == backwards)
    branch = int(art.point_data["branch"][sel][0])
    fig2, ax = plt.subplots(figsize=(10, 4), dpi=100)
    cmap = ListedColormap([COLOURS[n] for n in graph.status_names])
    st = course.status[:, :, branch]
    angles = np.degrees(graph.grid[:, -1])
    ax.imshow(st.T if len(graph.grid_shape) == 1 else st.reshape(len(st), *graph.grid_shape)[:, graph.grid_shape[0] // 2].T,
              origin="lower", aspect="auto", cmap=cmap, vmin=-0.5, vmax=len(graph.status_names) - 0.5,
              interpolation="nearest", extent=(0, len(st), angles.min(), angles.max()))
    qp = np.degrees(q[:, -1])
    ax.plot(np.arange(len(qp)) + 0.5, (qp + 180) % 360 - 180 if cell.positioner.limits.endless[-1] else qp, "k.", ms=2)
    ax.set_xlabel("task point")
    ax.set_ylabel("positioner (last axis, deg)")
    ax.set_title(f"chosen path over the status map, branch {branch}", fontsize=9)
    buf2 = io.BytesIO()
    fig2.savefig(buf2, format="png")
    plt.close(fig2)
    write_bytes_atomic(out_file, buf.getvalue())
    write_bytes_atomic(str(out_file).removesuffix(".png") + "-map.png", buf2.getvalue())
