"""fp-graph: every robot + positioner state for every task frame of a path."""

import click

from fpcell.cli.common import (StageCommand, common_options, config_options, echo_config, echo_json, jobs_option,
                               output_option, progress, reports_errors, version_option)
from fpcell.core.errors import InfeasibleError, UsageError

MAX_LISTED = 20


@click.command(cls=StageCommand, context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("path_file", metavar="PATH.npz")
@output_option
@click.option("--cell", "cell_name", required=True, metavar="CELL", help="Cell directory or reference cell name.")
@click.option("--allow-infeasible", is_flag=True, help="Write the graph even if some task points have no admissible node.")
@jobs_option("for the node evaluation")
@click.option("--plot", "plot_file", default=None, metavar="FILE.png",
              help="Draw the status map (task index × positioner angle, one panel per branch).")
@config_options
@common_options
@version_option("fp-graph")
@reports_errors("fp-graph")
def main(path_file, output, cell_name, allow_infeasible, jobs, plot_file, config_file, overrides, dump_config, as_json,
         verbose, quiet):
    """Sample the positioner, solve every IK branch, and classify every node of PATH.npz as OK,
    NO_IK, JOINT_LIMIT, SINGULAR, COLLISION or UNCHECKED; write OUTPUT (graph.npz)."""
    from fpcell.cam.artefact import check_path_cell, read_path_digested
    from fpcell.cell.model import load_cell
    from fpcell.config import stage_section
    from fpcell.graph.artefact import write_graph
    from fpcell.graph.pipeline import build_graph

    if output == "-" and as_json:
        raise UsageError("-o - writes the artefact to stdout; drop --json or give an output file")
    cell = load_cell(cell_name)
    if dump_config:
        return echo_config(("graph",), config_file, cell, overrides)
    path, path_digest = read_path_digested(path_file)
    check_path_cell(path, path_file, cell)
    section, sources = stage_section("graph", config_file, cell, overrides)
    art, infeasible, timing = build_graph(path, path_digest, cell, section, sources,
                                          progress=lambda msg: progress(f"fp-graph: {msg}", quiet), jobs=jobs)
    summary = art.envelope.summary
    report = {"output": output, "infeasible": [vars(p) for p in infeasible], "seconds": round(timing["total_s"], 3),
              **summary}
    if infeasible and not allow_infeasible:
        if as_json:
            echo_json(report)
        lines = [f"{p.course_id} point {p.point}: {p.reason}" for p in infeasible[:MAX_LISTED]]
        more = f" (and {len(infeasible) - MAX_LISTED} more)" if len(infeasible) > MAX_LISTED else ""
        raise InfeasibleError(f"{len(infeasible)} task points have no admissible node{more}: "
                              + "; ".join(lines) + "; rerun with --allow-infeasible to write the graph anyway")
    write_graph(output, art)
    if plot_file:
        from fpcell.graph.plot import plot_status
        plot_status(art, plot_file)
    if as_json:
        echo_json(report)
    elif not quiet:
        lines = [f"fp-graph: {len(art.courses)} courses, {summary['positioner_samples']} positioner samples × "
                 f"{summary['branches']} branches, {timing['total_s']:.2f} s -> {output}"]
        for c in summary["courses"]:
            st = ", ".join(f"{k} {v}" for k, v in c["by_status"].items() if v)
            lines.append(f"  {c['id']}{' reversed' if c['reversed'] else ''}: {c['points']} points, {c['nodes']} nodes, admissible {c['admissible']} "
                         f"(min {c['min_admissible_per_point']} per point); {st}")
        if infeasible:
            lines.append(f"  warning: {len(infeasible)} task points without an admissible node (written anyway)")
        click.echo("\n".join(lines), err=output == "-")
