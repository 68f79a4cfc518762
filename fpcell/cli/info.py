"""fp-info: a readable summary of any artefact file or cell."""

from pathlib import Path

import click

from fpcell.cli.common import common_options, echo_json, reports_errors, version_option
from fpcell.core.errors import EXIT_CONFIG, ConfigError


def _is_cell(target: str) -> bool:
    p = Path(target)
    if p.name == "cell.yaml" or (p.is_dir() and (p / "cell.yaml").is_file()):
        return True
    from fpcell.cell.model import named_cell
    return not p.exists() and named_cell(target) is not None


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("target")
@click.option("--check", is_flag=True,
              help="For a cell: also run its self-checks (kinematics vs URDF, IK round trip, part mesh); "
                   "exit 3 if one fails.")
@common_options
@version_option("fp-info")
@reports_errors("fp-info")
def main(target: str, check: bool, as_json: bool, verbose: int, quiet: int) -> None:
    """Summarise TARGET: an artefact (.npz, .mcap), a cell directory, its cell.yaml, or a
    reference cell name (kind, version, provenance, sizes, key figures)."""
    if _is_cell(target):
        from fpcell.cell.checks import check_cell
        from fpcell.cell.model import load_cell
        from fpcell.cell.summary import cell_summary, format_cell_summary

        cell = load_cell(target)
        summary = cell_summary(cell)
        if check:
            summary["checks"] = [{"name": c.name, "ok": c.ok, "detail": c.detail} for c in check_cell(cell)]
        if as_json:
            echo_json(summary)
        else:
            click.echo(format_cell_summary(summary))
        if check and not all(c["ok"] for c in summary["checks"]):
            failed = ", ".join(c["name"] for c in summary["checks"] if not c["ok"])
            click.echo(f"fp-info: error: {target}: cell check failed: {failed}", err=True)
            raise SystemExit(EXIT_CONFIG)
        return
    if check:
        raise ConfigError(f"{target}: --check applies to cells only")
    from fpcell.io.info import artefact_info, format_artefact_info

    info = artefact_info(target)
    if as_json:
        echo_json(info)
    else:
        click.echo(format_artefact_info(info))
