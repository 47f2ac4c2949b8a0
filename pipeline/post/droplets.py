"""Droplets by connected-component labelling (CCL) of liquid particles (paper section 3).

Connectivity criterion: two liquid fluid particles belong to the same liquid
structure when their distance is at most ``link * dx`` (default ``link = 1.5``:
on the initial lattice this joins face (dx) and edge-diagonal (sqrt 2 dx)
neighbours, while one row of gas particles between two liquid particles, a gap of
2 dx, separates them). Components are found with a Numba union-find over a cell
list of cell size ``link * dx`` (``label_particles``); ``label_particles_scipy``
(scipy cKDTree + ``sparse.csgraph.connected_components``) is the reference.

Per droplet: volume V = sum of particle volumes, volume-equivalent diameter
D = (6 V / pi)^(1/3) (3D; area-equivalent (4 A / pi)^(1/2) in 2D), mass-weighted
centroid and velocity, sphericity and whether it is *detached* from the liquid
still attached to the injector (no particle within ``link * dx`` of a wall or
buffer particle, optionally only those upstream of ``attach_below`` along the axis).
Sphericity is sqrt(lambda_min / lambda_max) of the mass-weighted gyration tensor,
each particle counted as a cube of side dx (own inertia dx^2 / 12): 1 for a
sphere or a single particle, -> 0 for a ligament. Droplets with D below
``min_diameter * dx`` (paper section 9: 2 dx) are dismissed. Droplets are numbered
0..K-1 in the order of their smallest particle id.

References
----------
Chaussonnet et al. 2020, sections 3 and 9; Rosenfeld & Pfaltz 1966 (CCL).
"""

from __future__ import annotations

import itertools
import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numba as nb
import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from solver.particles import Kind, ParticleSet

from .common import fluid_mask, h5_atomic, iter_snapshots, new_figure, savefig_atomic, volume_of

# ----------------------------------------------------------------------------- CCL


@nb.njit(cache=True)
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving
        i = parent[i]
    return i


@nb.njit(cache=True)
def _lookup(keys, starts, dense, key):
    """(start, end) of the sorted particles in cell ``key``."""
    if dense:
        if key < 0 or key >= len(starts) - 1:
            return 0, 0
        return starts[key], starts[key + 1]
    lo, hi = 0, len(keys)
    while lo < hi:
        mid = (lo + hi) >> 1
        if keys[mid] < key:
            lo = mid + 1
        else:
            hi = mid
    if lo < len(keys) and keys[lo] == key:
        return starts[lo], starts[lo + 1]
    return 0, 0


@nb.njit(cache=True)
def _union_cells(xs, skey, keys, starts, dense, offsets, cut2):
    n, dim = xs.shape
    parent = np.arange(n)
    for i in range(n):
        ki = skey[i]
        for o in range(len(offsets)):
            off = offsets[o]
            a, b = _lookup(keys, starts, dense, ki + off)
            if off == 0:
                a = i + 1
            for j in range(a, b):
                d2 = 0.0
                for k in range(dim):
                    t = xs[i, k] - xs[j, k]
                    d2 += t * t
                if d2 <= cut2:
                    ri, rj = _find(parent, i), _find(parent, j)
                    if ri != rj:
                        if ri < rj:
                            parent[rj] = ri
                        else:
                            parent[ri] = rj
    for i in range(n):
        parent[i] = _find(parent, i)
    return parent


def build_cells(x: np.ndarray, cutoff: float, *, half: bool):
    """Cell list of cell size ``cutoff``: (order, sorted keys, unique keys, starts,
    dense, stencil key offsets). ``dense``: ``starts`` indexed by cell key directly,
    else by position in the unique keys (binary search). ``half``: the half stencil
    (own cell first) for pair loops, else all 3^dim cells."""
    n, dim = x.shape
    lo = x.min(axis=0)
    ci = np.floor((x - lo) / cutoff).astype(np.int64) + 1  # one empty layer each side
    dims = ci.max(axis=0) + 2
    strides = np.ones(dim, np.int64)
    for k in range(dim - 2, -1, -1):
        strides[k] = strides[k + 1] * dims[k + 1]
    key = ci @ strides
    order = np.argsort(key, kind="stable")
    skey = key[order]
    ncell = int(np.prod(dims.astype(np.float64)))
    dense = ncell <= max(8 * n, 1 << 20) and ncell < (1 << 31)
    if dense:
        starts = np.searchsorted(skey, np.arange(ncell + 1, dtype=np.int64)).astype(np.int64)
        keys = np.zeros(0, np.int64)
    else:
        keys, first = np.unique(skey, return_index=True)
        starts = np.append(first, n).astype(np.int64)
    offs = [o for o in itertools.product((-1, 0, 1), repeat=dim) if not half or o >= (0,) * dim]
    offsets = np.array([np.dot(o, strides) for o in offs], np.int64)
    return order, skey, keys, starts, dense, offsets


def label_particles(x: np.ndarray, cutoff: float) -> np.ndarray:
    """Connected components of the graph "|x_i - x_j| <= cutoff": labels 0..K-1 (n,).

    Numba union-find over a cell list (cell size = cutoff, half stencil); labels are
    numbered in order of each component's first particle."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    n, dim = x.shape
    if n == 0:
        return np.zeros(0, np.int64)
    order, skey, keys, starts, dense, offsets = build_cells(x, cutoff, half=True)
    root_sorted = _union_cells(x[order], skey, keys, starts, dense, offsets, cutoff * cutoff)
    root = np.empty(n, np.int64)
    root[order] = order[root_sorted]  # roots as original particle indices
    # number components by their first particle (original order)
    _, first_idx, inv = np.unique(root, return_index=True, return_inverse=True)
    rank = np.empty(len(first_idx), np.int64)
    rank[np.argsort(first_idx, kind="stable")] = np.arange(len(first_idx))
    return rank[inv.ravel()]


def label_particles_scipy(x: np.ndarray, cutoff: float) -> np.ndarray:
    """Reference CCL: cKDTree pairs + ``scipy.sparse.csgraph.connected_components``,
    numbered like ``label_particles``."""
    n = len(x)
    pairs = cKDTree(x).query_pairs(cutoff, output_type="ndarray")
    g = sparse.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, lab = csgraph.connected_components(g, directed=False)
    _, first_idx, inv = np.unique(lab, return_index=True, return_inverse=True)
    rank = np.empty(len(first_idx), np.int64)
    rank[np.argsort(first_idx, kind="stable")] = np.arange(len(first_idx))
    return rank[inv.ravel()]


# ----------------------------------------------------------------------------- droplets


def equivalent_diameter(volume: np.ndarray, dim: int) -> np.ndarray:
    """Volume-equivalent diameter: (6V/pi)^(1/3) in 3D, (4A/pi)^(1/2) in 2D, L in 1D."""
    volume = np.asarray(volume, dtype=float)
    if dim == 3:
        return np.cbrt(6.0 * volume / math.pi)
    if dim == 2:
        return np.sqrt(4.0 * volume / math.pi)
    return volume


@dataclass
class DropletTable:
    """Droplets of one snapshot; ``ids[offsets[k]:offsets[k+1]]`` are droplet k's particle ids."""

    time: float
    step: int
    dx: float
    dim: int
    label: np.ndarray
    n_particles: np.ndarray
    volume: np.ndarray
    mass: np.ndarray
    diameter: np.ndarray
    centroid: np.ndarray
    velocity: np.ndarray
    sphericity: np.ndarray
    detached: np.ndarray
    ids: np.ndarray
    offsets: np.ndarray
    attrs: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.label)

    def particle_ids(self, k: int) -> np.ndarray:
        return self.ids[self.offsets[k]:self.offsets[k + 1]]

    def id_labels(self) -> tuple[np.ndarray, np.ndarray]:
        """(ids, label of each id), ids sorted (for matching by id)."""
        lab = np.repeat(self.label, np.diff(self.offsets))
        o = np.argsort(self.ids, kind="stable")
        return self.ids[o], lab[o]


def default_liquid_phase(ps: ParticleSet) -> int:
    """Phase 1 when present (the paper's scenes list gas first), else 0."""
    return 1 if np.any(ps.phase == 1) else 0


def find_droplets(ps: ParticleSet, dx: float, *, liquid_phase: int | None = None,
                  link: float = 1.5, min_diameter: float = 2.0,
                  attach_kinds=(int(Kind.WALL), int(Kind.BUFFER)), attach_below: float | None = None,
                  axis: int = 2, time: float = 0.0, step: int = 0) -> DropletTable:
    """Label the liquid of one snapshot and measure each droplet (module docstring).

    ``link`` and ``min_diameter`` are in units of ``dx``."""
    dim = ps.dim
    if liquid_phase is None:
        liquid_phase = default_liquid_phase(ps)
    sel = np.flatnonzero(fluid_mask(ps, liquid_phase))
    x = ps.x[sel]
    lab = label_particles(x, link * dx)
    K = int(lab.max()) + 1 if len(lab) else 0
    # number droplets by their smallest particle id (independent of storage order)
    first = np.full(K, np.iinfo(np.int64).max)
    np.minimum.at(first, lab, ps.id[sel])
    rank = np.empty(K, np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(K)
    lab = rank[lab]
    m = ps.m[sel]
    vol = volume_of(ps)[sel]
    mass = np.bincount(lab, m, K)
    volume = np.bincount(lab, vol, K)
    npart = np.bincount(lab, minlength=K)
    msafe = np.where(mass > 0, mass, 1.0)
    cen = np.stack([np.bincount(lab, m * x[:, k], K) for k in range(dim)], 1) / msafe[:, None]
    vel = np.stack([np.bincount(lab, m * ps.v[sel, k], K) for k in range(dim)], 1) / msafe[:, None]
    rel = x - cen[lab]
    gyr = np.empty((K, dim, dim))
    for a in range(dim):
        for b in range(a, dim):
            g = np.bincount(lab, m * rel[:, a] * rel[:, b], K) / msafe
            if a == b:
                g = g + dx * dx / 12.0
            gyr[:, a, b] = gyr[:, b, a] = g
    ev = np.linalg.eigvalsh(gyr) if K else np.zeros((0, dim))
    spher = np.sqrt(np.clip(ev[:, 0], 0, None) / ev[:, -1]) if K else np.zeros(0)
    # attached to the injector: any particle within link*dx of a wall/buffer particle
    solid = np.isin(ps.kind, np.asarray(attach_kinds, np.int8))
    if attach_below is not None:
        solid &= ps.x[:, axis] <= attach_below
    attached = np.zeros(K, bool)
    if solid.any() and len(x):
        d, _ = cKDTree(ps.x[solid]).query(x, k=1, distance_upper_bound=link * dx * (1 + 1e-9))
        touch = np.isfinite(d)
        attached[np.unique(lab[touch])] = True
    diam = equivalent_diameter(volume, dim)
    keep = np.flatnonzero(diam >= min_diameter * dx * (1 - 1e-12))
    new = -np.ones(K, np.int64)
    new[keep] = np.arange(len(keep))
    plab = new[lab]
    o = np.argsort(plab, kind="stable")
    o = o[plab[o] >= 0]
    ids = ps.id[sel][o]
    offsets = np.concatenate([[0], np.cumsum(npart[keep])]).astype(np.int64)
    return DropletTable(time=float(time), step=int(step), dx=float(dx), dim=dim,
                        label=np.arange(len(keep), dtype=np.int64), n_particles=npart[keep],
                        volume=volume[keep], mass=mass[keep], diameter=diam[keep],
                        centroid=cen[keep], velocity=vel[keep], sphericity=spher[keep],
                        detached=~attached[keep], ids=ids, offsets=offsets,
                        attrs=dict(link=link, min_diameter=min_diameter, liquid_phase=int(liquid_phase)))


_TABLE_FIELDS = ("label", "n_particles", "volume", "mass", "diameter", "centroid", "velocity",
                 "sphericity", "detached", "ids", "offsets")
_UNITS = dict(label="1", n_particles="1", volume="m^3", mass="kg", diameter="m", centroid="m",
              velocity="m/s", sphericity="1", detached="1", ids="1", offsets="1")


def droplet_tables(rundir, *, dx: float | None = None, **kw):
    """Yield a DropletTable per snapshot of ``rundir`` (one snapshot in memory)."""
    sel = {k: kw.pop(k) for k in ("first", "last", "every", "t_min", "t_max") if k in kw}
    for path, ps, attrs in iter_snapshots(rundir, **sel):
        yield find_droplets(ps, float(dx or attrs["dx"]), time=float(attrs["time"]),
                            step=int(attrs["step"]), **kw)


def write_droplets(rundir, out, *, png: str | Path | None = None, **kw) -> dict:
    """``airblast droplets``: CCL of every snapshot into ``out`` (HDF5, layout in
    docs/data-format.md) and a PNG of the diameter distribution. Returns a summary."""
    t0 = _time.perf_counter()
    n_snap, n_drop, diam_all = 0, 0, []
    with h5_atomic(out) as h5:
        for tab in droplet_tables(rundir, **kw):
            g = h5.create_group(f"snap_{tab.step:08d}")
            for name in _TABLE_FIELDS:
                ds = g.create_dataset(name, data=getattr(tab, name))
                ds.attrs["unit"] = _UNITS[name]
            g.attrs.update(time=tab.time, step=tab.step, dx=tab.dx, dim=tab.dim,
                           n_droplets=len(tab), **tab.attrs)
            n_snap += 1
            n_drop += len(tab)
            diam_all.append(tab.diameter[tab.detached])
        h5.attrs.update(n_snapshots=n_snap, rundir=str(rundir),
                        criterion="|x_i - x_j| <= link * dx between liquid fluid particles")
    d = np.concatenate(diam_all) if diam_all else np.zeros(0)
    if png is not None:
        fig, ax = new_figure(figsize=(5, 3.5))
        if len(d):
            ax.hist(d * 1e6, bins=30, color="tab:blue")
        ax.set_xlabel("D [um] (detached droplets)")
        ax.set_ylabel("count over all snapshots")
        savefig_atomic(fig, png)
    return dict(n_snapshots=n_snap, n_droplets=n_drop, n_detached=int(len(d)),
                wall_s=_time.perf_counter() - t0)


def read_droplets(path):
    """Yield the DropletTables of a droplets file in step order (one at a time)."""
    import h5py
    with h5py.File(path, "r") as h5:
        for name in sorted(k for k in h5.keys() if k.startswith("snap_")):
            g = h5[name]
            a = dict(g.attrs)
            data = {f: g[f][...] for f in _TABLE_FIELDS}
            yield DropletTable(time=float(a["time"]), step=int(a["step"]), dx=float(a["dx"]),
                               dim=int(a["dim"]), attrs={k: a[k] for k in ("link", "min_diameter")
                                                         if k in a}, **data)
