"""Atomic file writes: a run killed midway leaves the old file or the new one, never half.

Each writer writes a temporary file in the target's folder, flushes and fsyncs it, then renames
it over the target (``os.replace`` is atomic on POSIX within one file system).
"""

from __future__ import annotations

import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, creating the folder if needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_json(path: Path, doc) -> None:
    """Write ``doc`` as compact JSON (one line per top-level array row is not attempted)."""
    atomic_write_bytes(path, (json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n").encode())


def atomic_savez(path: Path, **arrays) -> None:
    """``numpy.savez_compressed`` to ``path`` atomically."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())
