"""Command line of the reference pipeline: ``python -m fem_reference --help``."""

from __future__ import annotations

import os
import sys


def _one_thread_per_process() -> None:
    """One BLAS/OpenMP thread per worker process: parallelism comes from running jobs side by
    side. Set (where not set already) before NumPy and the solvers are imported."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


if __name__ == "__main__":
    _one_thread_per_process()
    from .cli import main

    sys.exit(main())
