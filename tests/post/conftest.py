"""Synthetic run directories written by hand with only the minimal layout
(``id x v m rho phase kind`` + attrs time, step, dx, dim), as docs/data-format.md allows."""

import sys
from pathlib import Path

# pytest puts tests/ on sys.path (tests/conftest.py, no __init__.py), where the
# directory tests/solver/ then shadows the real ``solver`` package as a namespace
# package (``from . import __version__`` in solver/io.py fails). Put the repository
# root first so the regular package wins.
_ROOT = str(Path(__file__).resolve().parents[2])
if sys.path[:1] != [_ROOT]:
    sys.path.insert(0, _ROOT)
if "solver" in sys.modules and getattr(sys.modules["solver"], "__file__", None) is None:
    for _k in [k for k in sys.modules if k == "solver" or k.startswith("solver.")]:
        del sys.modules[_k]

import h5py
import numpy as np
import pytest


def write_min_snapshot(rundir, step, time, dx, *, x, v=None, m=None, rho=None, phase=0, kind=0, ids=None):
    x = np.asarray(x, float)
    n, dim = x.shape
    d = Path(rundir) / "snapshots"
    d.mkdir(parents=True, exist_ok=True)
    full = lambda a, dt: np.broadcast_to(np.asarray(a, dt), (n,)).copy()
    with h5py.File(d / f"snap_{step:08d}.h5", "w") as h5:
        h5["id"] = np.arange(n, dtype=np.int64) if ids is None else np.asarray(ids, np.int64)
        h5["x"] = x
        h5["v"] = np.zeros_like(x) if v is None else np.asarray(v, float)
        h5["rho"] = full(1000.0 if rho is None else rho, np.float64)
        h5["m"] = full(h5["rho"][...] * dx**dim if m is None else m, np.float64)
        h5["phase"] = full(phase, np.int8)
        h5["kind"] = full(kind, np.int8)
        h5.attrs.update(time=float(time), step=int(step), dx=float(dx), dim=int(dim))


def lattice(lo, hi, dx):
    """Cell-centred lattice points of spacing dx in the box [lo, hi)."""
    axes = [np.arange(a + 0.5 * dx, b, dx) for a, b in zip(lo, hi)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(lo))


def ball(center, radius, dx):
    """Lattice points of spacing dx inside a ball (lattice aligned on the centre)."""
    c = np.asarray(center, float)
    k = int(np.ceil(radius / dx)) + 1
    g = np.arange(-k, k + 1) * dx
    pts = np.stack(np.meshgrid(*([g] * len(c)), indexing="ij"), -1).reshape(-1, len(c))
    return c + pts[np.linalg.norm(pts, axis=1) <= radius]


@pytest.fixture
def write_snap():
    return write_min_snapshot


class _Synth:
    write_snapshot = staticmethod(write_min_snapshot)
    lattice = staticmethod(lattice)
    ball = staticmethod(ball)


@pytest.fixture
def synth():
    """Helpers to write synthetic run directories (functions above)."""
    return _Synth
