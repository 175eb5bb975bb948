"""One BLAS thread a process: a run's numbers do not depend on how many cores it had.

OpenBLAS splits a product by the threads it has, and the order of its sums with it; the
posture planner's SLSQP steps then part after some iterations, and its plan with them. Dask's
workers start with one BLAS thread (its `distributed.nanny.pre-spawn-environ`); the command
line asks for one before numpy loads, so that `lwa4-sim run` repeats a campaign's row. A
variable already set is left as it is.
"""

from __future__ import annotations

import os

#: The variables OpenBLAS, OpenMP and MKL read their thread count from when they load.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def one_blas_thread() -> None:
    """Ask for one BLAS thread (no effect once numpy has loaded its BLAS)."""
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
