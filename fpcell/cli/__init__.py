"""Thin click commands over the library; shared options and the error → exit-code map.

The commands run BLAS single-threaded (unless the environment says otherwise): their linear
algebra is on small batched matrices, where BLAS worker threads only spin, and ``--jobs``
parallelises across courses instead. Set before numpy is first imported, so here.

Started as an fp-* command, SIGINT and SIGTERM exit at once with one line from here on, while
the modules load (nothing is written yet); the command body then handles them itself
(fpcell.core.signals, with the same line).
"""

import os
import signal
import sys


def _exit_at_once(signum: int, _frame) -> None:
    name = signal.Signals(signum).name
    os.write(2, f"{os.path.basename(sys.argv[0])}: interrupted by {name}; no partial output left\n".encode())
    os._exit(128 + signum)


if os.path.basename(sys.argv[0]).startswith("fp-"):
    signal.signal(signal.SIGINT, _exit_at_once)
    signal.signal(signal.SIGTERM, _exit_at_once)

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
