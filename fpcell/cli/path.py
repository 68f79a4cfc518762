"""fp-path: fiber courses and task frames from a part's CAD mesh."""

import click

from fpcell.cli.common import (StageCommand, common_options, config_options, echo_config, echo_json, output_option,
                               progress, reports_errors, version_option, warn)
from fpcell.core.errors import UsageError


@click.command(cls=StageCommand, context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("part", required=False)
@output_option
@click.option("--cell", "cell_name", default=None, metavar="CELL",
              help="Cell directory or reference cell name: its part is the default PART and its "
                   "process.yaml the default config.")
@click.option("--units", type=click.Choice(["m", "mm"]), default=None,
              help="Units of PART's coordinates (default: the cell's part units, else m).")
@click.option("--plot", "plot_file", default=None, metavar="FILE.png",
              help="Draw the courses on the part (needs the plot extra: pip install 'fpcell[plot]').")
@config_options
@common_options
@version_option("fp-path")
@reports_errors("fp-path")
def main(part, output, cell_name, units, plot_file, config_file, overrides, dump_config, as_json, verbose, quiet):
    """Generate the courses of every ply on PART (STL, OBJ, PLY, OFF, GLB; STEP with the step
    extra) and write their task frames to OUTPUT (path.npz)."""
    from pathlib import Path

    from fpcell.cam.artefact import write_path
    from fpcell.cam.pipeline import build_path
    from fpcell.config import stage_section

    if output == "-" and as_json:
        raise UsageError("-o - writes the artefact to stdout; drop --json or give an output file")
    cell = None
    if cell_name is not None:
        from fpcell.cell.model import load_cell
        cell = load_cell(cell_name)
    if dump_config:
        return echo_config(("path",), config_file, cell, overrides)
    if part is None and cell is None:
        raise UsageError("give PART (a mesh file) or --cell CELL to take the cell's part")
    mesh_file = Path(part) if part is not None else cell.part.mesh_file
    scale = {"m": 1.0, "mm": 1e-3}[units] if units else (cell.part.scale if cell is not None else 1.0)
    section, sources = stage_section("path", config_file, cell, overrides)
    progress(f"fp-path: generating courses on {mesh_file}", quiet)
    art, warnings = build_path(mesh_file, scale, section, sources, cell.digest if cell else None)
    for w in warnings:
        warn("fp-path", w, quiet)
    write_path(output, art)
    if plot_file:
        from fpcell.cam.plot import plot_path
        plot_path(art, mesh_file, scale, plot_file)
    summary = art.envelope.summary
    if as_json:
        echo_json({"output": output, **summary})
    elif not quiet:
        lines = [f"fp-path: {summary['total_courses']} courses, {summary['total_points']} task points -> {output}"]
        for p in summary["plies"]:
            lines.append(f"  ply {p['name']:<12} {p['method']:<8} {p['angle_deg']:>7.2f} deg  {p['courses']:>4} courses "
                         f"{p['points']:>7} points {p['length_m']:>9.3f} m  coverage {100 * p['coverage']:.1f} %  "
                         f"max gap {p['max_gap_mm']:.2f} mm  max overlap {p['max_overlap_mm']:.2f} mm")
        click.echo("\n".join(lines), err=output == "-")
