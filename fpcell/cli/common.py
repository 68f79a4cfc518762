"""What every fp-* command shares: options (--config, --set, --dump-config, --version), error
handling with exit codes, output helpers.

Exit codes (documented in the README): 0 ok, 1 internal error, 2 usage, 3 bad config or cell,
4 bad or mismatched artefact, 5 infeasible task. A user error prints one line on stderr and
never a traceback; an internal error prints one line too, and the traceback with ``-v``.
SIGINT and SIGTERM exit 130 and 143 with one line, after removing every temporary file.
"""

import copy
import functools
import json
import signal
import sys
import traceback
from typing import Any, Callable

import click
import numpy as np

from fpcell.core.errors import EXIT_INTERNAL, FpcellError
from fpcell.core.signals import Interrupted, exit_on_signal, handled_signals


def output_option(f: Callable) -> Callable:
    return click.option("-o", "--output", "output", required=True, metavar="FILE",
                        help="Output file ('-' for stdout).")(f)


def jobs_option(what: str) -> Callable:
    """``--jobs N``: worker processes doing ``what`` (the result is the same for any N)."""
    return click.option("--jobs", type=click.IntRange(1, 64), default=1, show_default=True,
                        help=f"Worker processes {what} (same result for any value).")


OUTPUT_PARAMS = ("output", "outdir", "dialect")  # what --dump-config does without: it writes nothing


class StageCommand(click.Command):
    """A stage command: with ``--dump-config`` (print the config and exit) the options naming
    what to write (OUTPUT_PARAMS) are not required."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        ctx.meta["dump_config"] = "--dump-config" in args
        return super().parse_args(ctx, args)

    def get_params(self, ctx: click.Context) -> list[click.Parameter]:
        params = super().get_params(ctx)
        if not ctx.meta.get("dump_config"):
            return params
        return [_optional(p) if p.name in OUTPUT_PARAMS else p for p in params]


def _optional(param: click.Parameter) -> click.Parameter:
    param = copy.copy(param)
    param.required = False
    return param


def cell_option(what: str) -> Callable:
    """``--cell CELL`` on a stage that reads its cell from its input ``what``: a cell to open instead
    of the one ``what`` records (moved or copied); its files must still be those ``what`` was made for."""
    return click.option("--cell", "cell_name", default=None, metavar="CELL",
                        help=f"Cell directory or name to use instead of the one {what} records (e.g. the cell "
                             f"moved); its files must be those {what} was made for.")


def config_options(f: Callable) -> Callable:
    """``--config FILE``, ``--set SECTION.KEY=VALUE`` and ``--dump-config``; the layers are
    defaults < the cell's process.yaml < --config < --set, key by key."""
    f = click.option("--dump-config", "dump_config", is_flag=True,
                     help="Print the merged config of this stage as YAML, with the source of every key, and exit.")(f)
    f = click.option("--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE",
                     help="Override one config key (repeatable).")(f)
    f = click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
                     help="YAML config with one section per stage, over the defaults (configs/default.yaml) "
                          "and the cell's process.yaml.")(f)
    return f


def echo_config(sections: tuple[str, ...], config_file: str | None, cell, overrides: tuple[str, ...]) -> None:
    """``--dump-config``: print the merged sections a stage uses, each key with its source."""
    from fpcell.config import dump_config, stage_section

    click.echo(dump_config({s: stage_section(s, config_file, cell, overrides) for s in sections}), nl=False)


def version_option(prog: str) -> Callable:
    """``--version``: the package version and the schema version of every artefact kind."""

    def show(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
        if value and not ctx.resilient_parsing:
            click.echo(version_text(prog))
            ctx.exit()

    return click.option("--version", is_flag=True, expose_value=False, is_eager=True, callback=show,
                        help="Print the version and the artefact schema versions, and exit.")


def version_text(prog: str) -> str:
    """E.g. ``fp-plan 0.1.0 (artefacts: path 1.0, graph 1.1, plan 1.0, traj 1.0; cell files fpcell.cell/1)``."""
    from fpcell import __version__
    from fpcell.cam import artefact as path
    from fpcell.cell.model import SCHEMA as CELL_SCHEMA
    from fpcell.graph import artefact as graph
    from fpcell.motion import pipeline as traj
    from fpcell.plan import pipeline as plan

    kinds = ", ".join(f"{m.KIND} {m.SCHEMA[0]}.{m.SCHEMA[1]}" for m in (path, graph, plan, traj))
    return f"{prog} {__version__} (artefacts: {kinds}; cell files {CELL_SCHEMA})"


def common_options(f: Callable) -> Callable:
    f = click.option("--json", "as_json", is_flag=True, help="Print a machine-readable summary on stdout.")(f)
    f = click.option("-q", "--quiet", count=True, help="Less output on stderr.")(f)
    f = click.option("-v", "--verbose", count=True, help="More output on stderr (tracebacks of internal errors).")(f)
    return f


def reports_errors(prog: str) -> Callable:
    """Decorator: run a command body, turning errors into one stderr line and an exit code."""

    def wrap(f: Callable) -> Callable:
        @functools.wraps(f)
        def run(*args: Any, **kwargs: Any) -> Any:
            with handled_signals(prog):
                try:
                    return f(*args, **kwargs)
                except KeyboardInterrupt as e:  # SIGINT or SIGTERM (Interrupted), after every cleanup ran
                    exit_on_signal(prog, e.signum if isinstance(e, Interrupted) else signal.SIGINT)
                except FpcellError as e:
                    click.echo(f"{prog}: error: {e}", err=True)
                    sys.exit(e.exit_code)
                except (click.exceptions.Exit, click.ClickException, SystemExit):
                    raise
                except Exception as e:  # an internal error: still one line unless -v
                    if kwargs.get("verbose"):
                        traceback.print_exc()
                    click.echo(f"{prog}: internal error: {type(e).__name__}: {e} (rerun with -v for the "
                               "traceback and report it)", err=True)
                    sys.exit(EXIT_INTERNAL)

        return run

    return wrap


def to_plain(obj: Any) -> Any:
    """Numpy scalars/arrays inside nested data → plain Python for JSON."""
    if isinstance(obj, dict):
        return {str(k): to_plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def echo_json(data: Any) -> None:
    """Print data as sorted, indented JSON on stdout."""
    click.echo(json.dumps(to_plain(data), sort_keys=True, indent=2))


def progress(message: str, quiet: int = 0) -> None:
    """A progress line on stderr, only when stderr is a terminal."""
    if not quiet and sys.stderr.isatty():
        click.echo(message, err=True)


def warn(prog: str, message: str, quiet: int = 0) -> None:
    """A warning line on stderr (silenced by -qq)."""
    if quiet < 2:
        click.echo(f"{prog}: warning: {message}", err=True)

