"""Shared helpers of the post-processing stages: snapshot iteration, particle
selection, cylindrical coordinates around the nozzle axis, atomic HDF5/PNG output."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import h5py
import numpy as np

from solver.io import atomic_path, list_snapshots, read_snapshot
from solver.particles import Kind, ParticleSet


def iter_snapshots(rundir, *, first: int | None = None, last: int | None = None,
                   every: int = 1, t_min: float | None = None,
                   t_max: float | None = None) -> Iterator[tuple[Path, ParticleSet, dict]]:
    """Yield ``(path, particles, attrs)`` one snapshot at a time (never the whole run).

    ``first``/``last`` bound the step number, ``every`` keeps one snapshot in
    ``every``, ``t_min``/``t_max`` bound the time attribute (all inclusive)."""
    paths = list_snapshots(rundir)
    if not paths:
        raise FileNotFoundError(f"no snapshots in {Path(rundir) / 'snapshots'}")
    kept = 0
    for path in paths:
        step = int(path.stem.split("_")[1])
        if (first is not None and step < first) or (last is not None and step > last):
            continue
        if t_min is not None or t_max is not None:
            with h5py.File(path, "r") as h5:
                t = float(h5.attrs["time"])
            if (t_min is not None and t < t_min) or (t_max is not None and t > t_max):
                continue
        if kept % every == 0:
            ps, attrs = read_snapshot(path)
            yield path, ps, attrs
        kept += 1


def snapshot_times(rundir) -> list[tuple[Path, float]]:
    """(path, time) of every snapshot, reading only the attributes."""
    out = []
    for path in list_snapshots(rundir):
        with h5py.File(path, "r") as h5:
            out.append((path, float(h5.attrs["time"])))
    return out


def fluid_mask(ps: ParticleSet, phases=None) -> np.ndarray:
    """Fluid particles (kind 0), optionally only those whose phase index is in ``phases``."""
    sel = ps.kind == int(Kind.FLUID)
    if phases is not None:
        sel &= np.isin(ps.phase, np.atleast_1d(np.asarray(phases, dtype=np.int8)))
    return sel


@dataclass(frozen=True)
class Axis:
    """The nozzle axis: coordinate index ``axis`` through the point ``center``
    (the other coordinates). In 2D the radial coordinate is the signed distance
    to the axis line and there is no circumferential direction."""

    axis: int = 2
    center: tuple[float, ...] = (0.0, 0.0)

    def others(self, dim: int) -> list[int]:
        return [k for k in range(dim) if k != self.axis]

    def cylindrical(self, x: np.ndarray, v: np.ndarray | None = None):
        """Return ``r, z`` and, when ``v`` is given, ``u_z, u_r, u_theta``.

        3D: r >= 0, theta measured from the first remaining axis towards the second
        (right-handed about +axis when axis = 2); u_theta = (e_axis x e_r) . v."""
        dim = x.shape[1]
        z = x[:, self.axis]
        o = self.others(dim)
        c = np.asarray(self.center, dtype=float)[: len(o)]
        if dim == 1:
            r = np.zeros_like(z)
            if v is None:
                return r, z
            return r, z, v[:, 0], np.zeros_like(z), np.zeros_like(z)
        if dim == 2:
            r = x[:, o[0]] - c[0]
            if v is None:
                return r, z
            return r, z, v[:, self.axis], v[:, o[0]], np.zeros_like(z)
        # right-handed (e_a, e_b, e_axis): for axis 2 -> (x, y); axis 0 -> (y, z); axis 1 -> (z, x)
        a, b = {0: (1, 2), 1: (2, 0), 2: (0, 1)}[self.axis]
        ca, cb = (c[o.index(a)], c[o.index(b)])
        dxa, dxb = x[:, a] - ca, x[:, b] - cb
        r = np.hypot(dxa, dxb)
        if v is None:
            return r, z
        safe = np.where(r > 0, r, 1.0)
        ca_, sa_ = np.where(r > 0, dxa / safe, 1.0), np.where(r > 0, dxb / safe, 0.0)
        ur = v[:, a] * ca_ + v[:, b] * sa_
        ut = -v[:, a] * sa_ + v[:, b] * ca_
        return r, z, v[:, self.axis], ur, ut


def parse_axis(text: str | None, dim: int | None = None) -> Axis:
    """``"z"``, ``"z:0,0"`` or ``"2:0,0"`` -> Axis (CLI helper)."""
    if not text:
        return Axis()
    name, _, cen = text.partition(":")
    idx = {"x": 0, "y": 1, "z": 2}.get(name, None)
    idx = int(name) if idx is None else idx
    center = tuple(float(s) for s in cen.split(",")) if cen else (0.0, 0.0)
    return Axis(idx, center)


@contextlib.contextmanager
def h5_atomic(path) -> Iterator[h5py.File]:
    """An HDF5 file written under a temporary name and renamed on success."""
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as h5:
            yield h5


def savefig_atomic(fig, path) -> None:
    """Save a matplotlib figure (PNG) atomically and close it."""
    import matplotlib.pyplot as plt
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip(".") or "png", dpi=110)
    plt.close(fig)


def new_figure(*args, **kw):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt.subplots(*args, **kw)


def volume_of(ps: ParticleSet) -> np.ndarray:
    """Particle volume: ``vol`` when positive, else ``m / rho``."""
    vol = ps.vol
    fallback = np.where(ps.rho > 0, ps.m / np.where(ps.rho > 0, ps.rho, 1.0), 0.0)
    return np.where(vol > 0, vol, fallback)
