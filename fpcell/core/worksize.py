"""Work-size caps: what a stage would allocate or loop over, estimated from its settings and its
input before it starts, and refused beyond a cap with a ConfigError (exit 3) that names the keys,
the size they would need and the cap (README, "Config values").

The caps leave room for real cells (``make demo``'s graph needs a tenth of the node cap, its
trajectory a tenth of the sample cap); they stop a setting off by a few decimal places from
running for hours or exhausting memory.
"""

from fpcell.core.errors import ConfigError

MAX_TASK_POINTS = 1_000_000          # fp-path: task points of all courses
MAX_POSITIONER_SAMPLES = 200_000     # fp-graph and fp-plan stage II: positioner samples per task point
MAX_GRAPH_NODES = 200_000_000        # fp-graph: nodes of all courses (≈ 6 GB stored)
MAX_BAND_NODES = 20_000_000          # fp-plan stage II: nodes of one course's band (evaluated at once, ≈ 1 GB)
MAX_DENSE_SAMPLES = 5_000_000        # fp-smooth: dense verification samples (83 min of motion at 1 ms)


def count(n: float) -> str:
    """A count for a message: 3,600,000, or 3.6e+302 when too long to read (inf for no end)."""
    return f"{n:,.0f}" if n < 1e15 else f"{n:.3g}"


def check_size(size: float, cap: int, what: str, source: str, cause: str, fix: str) -> None:
    """ConfigError ``source: cause gives <size> <what>; at most <cap>: fix`` when size > cap."""
    if size > cap:
        raise ConfigError(f"{source}: {cause} gives {count(size)} {what}; at most {cap:,} are allowed: {fix}")
