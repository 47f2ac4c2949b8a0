"""Numba's on-disk cache, in a directory named by the hash of the package sources.

Numba keys a cached function by its own file's time stamp only. A pass inlines kernels
and pair terms from other files (solver.kernels, solver.terms.*), so editing one of
those left the passes that inline it loading stale machine code. A directory per
source hash makes any edit of the package start from a fresh cache. A user's
``NUMBA_CACHE_DIR`` is left as it is; an unwritable home keeps Numba's default
(``__pycache__`` beside the sources).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

import numba


def source_key(dirs) -> str:
    """SHA-256 (16 hex digits) of every ``*.py`` under ``dirs``, paths and contents."""
    h = hashlib.sha256()
    for d in dirs:
        d = Path(d)
        for f in sorted(d.rglob("*.py")):
            h.update(str(f.relative_to(d.parent)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def use_source_keyed_cache(dirs, name: str) -> Path | None:
    """Point Numba's cache for functions decorated from now on at
    $XDG_CACHE_HOME/airblast/numba/<name>-<source_key(dirs)>; returns it (None: left alone)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    path = base / "airblast" / "numba" / f"{name}-{source_key(dirs)}"
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    if not os.access(path, os.W_OK):
        return None
    numba.config.CACHE_DIR = str(path)
    _prune(path, name)
    return path


#: caches of other source versions unused this long are removed
STALE_S = 14 * 86400


def _prune(keep: Path, name: str) -> None:
    now = time.time()
    for old in keep.parent.glob(f"{name}-*"):
        if old != keep and now - old.stat().st_mtime > STALE_S:
            shutil.rmtree(old, ignore_errors=True)
