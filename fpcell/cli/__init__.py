"""Thin click commands over the library; shared options and the error → exit-code map.

The commands run BLAS single-threaded (unless the environment says otherwise): their linear
algebra is on small batched matrices, where BLAS worker threads only spin, and ``--jobs``
parallelises across courses instead. Set before numpy is first imported, so here.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
