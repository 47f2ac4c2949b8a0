"""Neighbour search: cell list (cells >= R), a per-particle neighbour list built
from it, locality sorting and periodic images; plus a brute-force reference.

Periodic images are handled here and by :func:`min_image` only, never inside the
physics terms' formulas. The list has a fixed capacity per particle; overflow is
detected and the list rebuilt larger, never silently truncated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np


@dataclass(frozen=True)
class Box:
    """Axis-aligned domain [lo, hi) with per-axis periodicity."""

    lo: np.ndarray
    hi: np.ndarray
    periodic: np.ndarray  # bool per axis

    @classmethod
    def make(cls, lo, hi, periodic) -> "Box":
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        per = np.asarray(periodic, dtype=np.bool_)
        if not (lo.shape == hi.shape == per.shape):
            raise ValueError("box lo, hi and periodic must have one entry per axis")
        if np.any(hi <= lo):
            raise ValueError(f"box hi {hi} must exceed lo {lo} on every axis")
        return cls(lo, hi, per)

    @property
    def length(self) -> np.ndarray:
        return self.hi - self.lo


@nb.njit(cache=True, inline="always")
def min_image(d, k, length, periodic):
    """Component ``k`` of a separation vector, folded to the nearest periodic image."""
    if periodic[k]:
        d -= length[k] * math.floor(d / length[k] + 0.5)
    return d


@nb.njit(cache=True, inline="always")
def separation(x, i, j, dim, length, periodic):
    """x_i - x_j as three components (zeros beyond dim), periodic images folded."""
    d0 = min_image(x[i, 0] - x[j, 0], 0, length, periodic)
    d1 = min_image(x[i, 1] - x[j, 1], 1, length, periodic) if dim > 1 else 0.0
    d2 = min_image(x[i, 2] - x[j, 2], 2, length, periodic) if dim > 2 else 0.0
    return d0, d1, d2


@nb.njit(cache=True)
def _cell_index(x, lo, inv_cs, ncell, periodic, length):
    n, dim = x.shape
    cell = np.empty(n, np.int64)
    coord = np.empty((n, dim), np.int64)
    for i in range(n):
        c = 0
        for k in range(dim):
            xk = x[i, k] - lo[k]
            if periodic[k]:
                xk -= length[k] * math.floor(xk / length[k])
            ck = int(xk * inv_cs[k])
            if ck < 0:
                ck = 0
            elif ck >= ncell[k]:
                ck = ncell[k] - 1
            coord[i, k] = ck
            c = c * ncell[k] + ck
        cell[i] = c
    return cell, coord


@nb.njit(cache=True)
def _counting_sort(cell, ncells):
    n = cell.size
    start = np.zeros(ncells + 1, np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(ncells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return order, start


@dataclass
class CellGrid:
    lo: np.ndarray
    cell_size: np.ndarray
    ncell: np.ndarray
    periodic: np.ndarray
    length: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray, box: Box, radius: float) -> "CellGrid":
        """Cells of size >= ``radius``: periodic axes tile the box exactly, the
        others span the particles' current extent (particles may leave the box)."""
        dim = x.shape[1]
        lo = box.lo.copy()
        hi = box.hi.copy()
        if len(x):
            free = ~box.periodic
            lo[free] = np.minimum(lo[free], x[:, free].min(axis=0)) if free.any() else lo[free]
            hi[free] = np.maximum(hi[free], x[:, free].max(axis=0) + 1e-12 * radius) if free.any() else hi[free]
        ext = hi - lo
        ncell = np.maximum(1, np.floor(ext / radius)).astype(np.int64)
        for k in range(dim):
            if box.periodic[k] and ncell[k] < 3:
                raise ValueError(
                    f"periodic axis {k} is {ext[k]:.6g} m long, shorter than 3 kernel radii "
                    f"({3 * radius:.6g} m): enlarge the domain or reduce dx")
        return cls(lo, ext / ncell, ncell, box.periodic.copy(), box.length.copy())

    def cells(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear cell index (N,) and integer cell coordinates (N, dim)."""
        return _cell_index(x, self.lo, 1.0 / self.cell_size, self.ncell, self.periodic, self.length)


def cell_order(x: np.ndarray, box: Box, radius: float) -> np.ndarray:
    """Permutation that sorts particles by cell (stable), for memory locality."""
    grid = CellGrid.fit(x, box, radius)
    cell, _ = grid.cells(x)
    order, _ = _counting_sort(cell, int(np.prod(grid.ncell)))
    return order


@nb.njit(cache=True, parallel=True)
def _fill_list(x, order, start, coord, ncell, periodic, length, radius, passive, n_rows, nbr, count):
    n, dim = x.shape
    cap = nbr.shape[1]
    r2max = radius * radius
    noff = 3 ** dim
    for i in range(n_rows, n):
        count[i] = 0
    for i in nb.prange(n_rows):
        cnt = 0
        for off in range(noff):
            o = off
            nc = 0
            ok = True
            for k in range(dim):
                dk = o % 3 - 1
                o //= 3
                ck = coord[i, k] + dk
                if periodic[k]:
                    ck = (ck + ncell[k]) % ncell[k]
                elif ck < 0 or ck >= ncell[k]:
                    ok = False
                    break
                nc = nc * ncell[k] + ck
            if not ok:
                continue
            for s in range(start[nc], start[nc + 1]):
                j = order[s]
                if j == i or passive[j]:
                    continue
                r2 = 0.0
                for k in range(dim):
                    d = min_image(x[i, k] - x[j, k], k, length, periodic)
                    r2 += d * d
                if r2 < r2max:
                    if cnt < cap:
                        nbr[i, cnt] = j
                    cnt += 1
        count[i] = cnt


@dataclass
class NeighbourList:
    """Neighbours (r < radius, self excluded) of each particle: ``nbr[i, :count[i]]``."""

    nbr: np.ndarray
    count: np.ndarray

    @property
    def n_pairs(self) -> int:
        return int(self.count.sum())


def estimate_capacity(dim: int, radius: float, dx: float) -> int:
    """Room for 1.8x the neighbours of a perfect lattice (compression, clustering)."""
    vol = {1: 2.0 * radius, 2: math.pi * radius**2, 3: 4.0 / 3.0 * math.pi * radius**3}[dim]
    return int(1.8 * vol / dx**dim) + 8


def build_neighbour_list(x: np.ndarray, box: Box, radius: float, capacity: int,
                         passive: np.ndarray | None = None, n_rows: int | None = None) -> NeighbourList:
    """Cell-list neighbour search, O(N); grows the capacity on overflow.

    ``passive`` (bool per particle) marks particles that have neighbours but are
    nobody's neighbour: the markers of permeable boundaries, which sense the flow
    without entering any sum. Only the first ``n_rows`` particles (default all) get
    neighbours; the others are neighbours only (an MPI rank's halo particles, whose
    own sums their owner computes: solver.parallel.halo)."""
    n_rows = len(x) if n_rows is None else n_rows
    if passive is None:
        passive = np.zeros(len(x), np.bool_)
    grid = CellGrid.fit(x, box, radius)
    cell, coord = grid.cells(x)
    order, start = _counting_sort(cell, int(np.prod(grid.ncell)))
    while True:
        nbr = np.empty((len(x), capacity), np.int32)
        count = np.empty(len(x), np.int32)
        _fill_list(x, order, start, coord, grid.ncell, grid.periodic, grid.length, radius, passive,
                   n_rows, nbr, count)
        most = int(count.max()) if len(count) else 0
        if most <= capacity:
            return NeighbourList(nbr, count)
        capacity = int(most * 1.25) + 8


def brute_force_pairs(x: np.ndarray, box: Box, radius: float) -> set[tuple[int, int]]:
    """Reference: all ordered pairs (i, j), i != j, closer than ``radius`` (minimum image)."""
    d = x[:, None, :] - x[None, :, :]
    for k in range(x.shape[1]):
        if box.periodic[k]:
            L = box.length[k]
            d[..., k] -= L * np.floor(d[..., k] / L + 0.5)
    r2 = (d**2).sum(-1)
    i, j = np.nonzero(r2 < radius * radius)
    return {(a, b) for a, b in zip(i.tolist(), j.tolist()) if a != b}
