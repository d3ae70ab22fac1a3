"""Atomic file writes: a run killed midway leaves the old file or the new one, never half.

Each writer writes a temporary file in the target's folder, flushes and fsyncs it, then renames
it over the target (``os.replace`` is atomic on POSIX within one file system).

In a worker process of the local pool (``executor``), :data:`PARENT_PID` holds the pid of the
client that started it; a write whose client is gone deletes its temporary file and ends the
worker instead of renaming it into place, so that a killed run's workers never add a result
file to the cache or the repository after the client died (the watchdog of
``executor._watch_parent`` ends them anyway, within ``executor.WATCH_SECONDS``).
"""

from __future__ import annotations

import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np


#: The pid of the client of this worker process (``None`` outside the local pool's workers).
PARENT_PID: int | None = None


def client_gone() -> bool:
    """Whether this is a pool worker whose client process has died (it was re-parented)."""
    return PARENT_PID is not None and os.getppid() != PARENT_PID


def replace(tmp, path) -> None:
    """``os.replace(tmp, path)``, unless this is a worker whose client is gone: then ``tmp`` is
    deleted and the process ends at once (exit status 1), writing nothing."""
    if client_gone():
        try:
            os.unlink(tmp)
        except OSError:
            pass
        os._exit(1)
    os.replace(tmp, path)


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
        replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


class TooLarge(ValueError):
    """A file that would exceed the cap every reader of its kind has; nothing was written."""


def atomic_write_json(path: Path, doc, max_bytes: int | None = None, what: str = "file") -> None:
    """Write ``doc`` as compact JSON (one line per top-level array row is not attempted).

    With ``max_bytes`` (a reader's cap, ``Scene.limits``), a document of more bytes raises
    :class:`TooLarge` naming the file, its size and the cap, and nothing is written: a file no
    reader takes is never left behind."""
    data = (json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n").encode()
    if max_bytes is not None and len(data) > max_bytes:
        raise TooLarge(f"{path}: the {what} takes {len(data)} bytes; every reader takes at most "
                       f"{max_bytes} (crates/scene/src/limits.rs): lower render.vertices or the "
                       f"number of depths")
    atomic_write_bytes(path, data)


def atomic_savez(path: Path, **arrays) -> None:
    """``numpy.savez_compressed`` to ``path`` atomically."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())
