"""One BLAS thread a process: a run's numbers do not depend on how many cores it had.

OpenBLAS splits a product by the threads it has, and the order of its sums with it. The
posture planner's SLSQP steps then part after some iterations, and its plan with them: on
campaign scene 46 of seed 0, `plan+safety+limits` arrived in the campaign (Dask's workers
start with one BLAS thread: its `distributed.nanny.pre-spawn-environ`) and stopped short in
a process of two threads. The command line asks for one thread before numpy loads, so that
`lwa4-sim run` repeats a campaign's row; a notebook that wants the same sets these
variables before it imports numpy. A variable already set is left as it is.
"""

from __future__ import annotations

import os

#: The variables OpenBLAS, OpenMP and MKL read their thread count from when they load.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def one_blas_thread() -> None:
    """Ask for one BLAS thread (no effect once numpy has loaded its BLAS)."""
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
