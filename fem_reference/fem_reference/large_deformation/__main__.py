"""The large-deformation studies: ``python -m fem_reference.large_deformation --help``
(:func:`fem_reference.large_deformation.study.main`)."""

from __future__ import annotations

import sys

from .study import main

if __name__ == "__main__":
    sys.exit(main())
