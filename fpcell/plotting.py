"""The optional matplotlib import shared by every ``--plot`` option."""

from fpcell.core.errors import UsageError


def pyplot():
    """matplotlib.pyplot with a file-only backend, or a one-line error saying what to install."""
    try:
        import matplotlib
    except ImportError:
        raise UsageError("--plot needs matplotlib; install it with pip install 'fpcell[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
