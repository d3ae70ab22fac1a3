"""Command line of the reference pipeline: ``python -m fem_reference --help``."""

from __future__ import annotations

import os

# One BLAS/OpenMP thread per worker process: parallelism comes from running jobs side by side.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import sys  # noqa: E402

from .cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
