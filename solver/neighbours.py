"""Neighbour search: cell list (cells >= R / 2), a per-particle neighbour list built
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
    """Component ``k`` of a separation vector, folded to the nearest periodic image.
    Most pairs need no fold: one comparison skips the division and floor for them."""
    if periodic[k] and abs(d) > 0.5 * length[k]:
        d -= length[k] * math.floor(d / length[k] + 0.5)
    return d


@nb.njit(cache=True, inline="always")
def wrap_into_box(xk, lo, length):
    """A coordinate on a periodic axis folded into [lo, lo + L). Only the particles that
    crossed the boundary this step pay for the modulo."""
    if xk < lo or xk >= lo + length:
        xk = lo + (xk - lo) % length
    return xk


@nb.njit(cache=True, inline="always")
def separation(x, i, j, dim, length, periodic):
    """x_i - x_j as three components (zeros beyond dim), periodic images folded."""
    d0 = min_image(x[i, 0] - x[j, 0], 0, length, periodic)
    d1 = min_image(x[i, 1] - x[j, 1], 1, length, periodic) if dim > 1 else 0.0
    d2 = min_image(x[i, 2] - x[j, 2], 2, length, periodic) if dim > 2 else 0.0
    return d0, d1, d2


#: rows of a pair pass per parallel chunk; each chunk allocates its scratch once
ROW_CHUNK = 64


@nb.njit(cache=True, inline="always")
def row_chunk(c, n):
    """Rows [start, stop) of chunk ``c`` of a pass over ``n`` rows (ROW_CHUNK each)."""
    return c * ROW_CHUNK, min(n, (c + 1) * ROW_CHUNK)


@nb.njit(cache=True, inline="always")
def n_row_chunks(n):
    return (n + ROW_CHUNK - 1) // ROW_CHUNK


@nb.njit(cache=True, inline="always")
def row_separations(x, i, nbr, cnt, dim, length, periodic, sep):
    """Pair geometry of row i before its physics: x_i - x_j of its ``cnt`` neighbours
    into ``sep[k, :cnt]`` (k < dim), |x_i - x_j| into ``sep[3, :cnt]``.

    Loops of their own with no branch per pair (a periodic axis is folded to the
    nearest image by d - L floor(d / L + 1/2), the same as :func:`min_image`), so LLVM
    vectorises the gathers, the folds and the square roots; the pair loop of the physics
    then reads them from this scratch. Measured on the density-gradient pass (2D,
    10,000 particles, 1 thread): 2.78 -> 1.65 ms."""
    for k in range(dim):
        xik = x[i, k]
        for jj in range(cnt):
            sep[k, jj] = xik - x[nbr[i, jj], k]
        if periodic[k]:
            L = length[k]
            for jj in range(cnt):
                sep[k, jj] -= L * math.floor(sep[k, jj] / L + 0.5)
    for jj in range(cnt):
        r2 = sep[0, jj] * sep[0, jj]
        if dim > 1:
            r2 += sep[1, jj] * sep[1, jj]
        if dim > 2:
            r2 += sep[2, jj] * sep[2, jj]
        sep[3, jj] = math.sqrt(r2)


@nb.njit(cache=True, inline="always")
def _axis_cell(xk, cs, ncell):
    """Cell along one axis of a coordinate ``xk`` from the grid's lower corner, clamped to
    the grid's ``ncell`` cells of size ``cs``, and the offset in that cell (0..cs)."""
    ck = min(max(int(xk / cs), 0), ncell - 1)
    return ck, min(max(xk - ck * cs, 0.0), cs)


@nb.njit(cache=True, parallel=True)
def _locate(x, lo, cs, ncell, periodic, length, xf, u):
    """Cell of each particle: linear index, integer coordinates; into ``xf`` the position
    with periodic axes folded into [lo, lo + L) as the cell sees it, into ``u`` the
    offset in the cell (0..cs)."""
    n, dim = x.shape
    cell = np.empty(n, np.int64)
    coord = np.empty((n, dim), np.int64)
    for i in nb.prange(n):
        c = 0
        for k in range(dim):
            xk = x[i, k] - lo[k]
            if periodic[k]:
                xk -= length[k] * math.floor(xk / length[k])
            ck, u[i, k] = _axis_cell(xk, cs[k], ncell[k])
            coord[i, k] = ck
            c = c * ncell[k] + ck
            xf[i, k] = lo[k] + xk if periodic[k] else x[i, k]
        cell[i] = c
    return cell, coord


@nb.njit(cache=True)
def _counting_sort(cell, ncells):
    order = np.empty(cell.size, np.int64)
    start = np.zeros(ncells + 1, np.int64)
    _counting_sort_into(cell, start, order)
    return order, start


@nb.njit(cache=True)
def _counting_sort_into(cell, start, order):
    """Stable counting sort by ``cell``: into ``order`` the particle of each slot, into
    ``start`` (ncells + 1, zeroed by the caller) each cell's first slot. Allocates
    nothing: each cell's start is advanced to the next cell's by the fill, then shifted
    back."""
    m = start.size - 1
    for i in range(cell.size):
        start[cell[i] + 1] += 1
    for c in range(m):
        start[c + 1] += start[c]
    for i in range(cell.size):
        c = cell[i]
        order[start[c]] = i
        start[c] += 1
    for c in range(m, 0, -1):
        start[c] = start[c - 1]
    start[0] = 0


#: cells per kernel radius in the neighbour search (cells of R / 2: see _fill_list)
SUBCELLS = 2


@dataclass
class CellGrid:
    lo: np.ndarray
    cell_size: np.ndarray
    ncell: np.ndarray
    periodic: np.ndarray
    length: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray, box: Box, radius: float, sub: int = 1, spans: bool = False) -> "CellGrid":
        """Cells of size >= ``radius / sub`` (R the kernel radius): periodic axes tile
        the box exactly, the others span the particles' current extent (particles may
        leave the box: outflow buffers), at most 2 R beyond the box. A particle further
        out (one flung away by a diverging run) is counted in an edge cell: clamping
        never shortens a distance, so the search stays exact and its memory bounded.
        ``spans``: the box is known to hold every particle (no extent to measure)."""
        dim = x.shape[1]
        lo = box.lo.copy()
        hi = box.hi.copy()
        free = ~box.periodic
        if len(x) and free.any() and not spans:
            lo[free] = np.maximum(np.minimum(lo[free], x[:, free].min(axis=0)), box.lo[free] - 2 * radius)
            hi[free] = np.minimum(np.maximum(hi[free], x[:, free].max(axis=0) + 1e-12 * radius),
                                  box.hi[free] + 2 * radius)
        ext = hi - lo
        ncell = np.maximum(1, np.floor(ext * sub / radius)).astype(np.int64)
        for k in range(dim):
            if box.periodic[k] and ncell[k] < 3 * sub:
                raise ValueError(
                    f"periodic axis {k} is {ext[k]:.6g} m long, shorter than 3 kernel radii "
                    f"({3 * radius:.6g} m): enlarge the domain or reduce dx")
        return cls(lo, ext / ncell, ncell, box.periodic.copy(), box.length.copy())

    def locate(self, x: np.ndarray):
        """Linear cell index (N,), integer cell coordinates (N, dim), the positions with
        periodic axes folded as the cells see them and the offsets in the cells (N, dim)."""
        xf = np.empty_like(x)
        u = np.empty_like(x)
        cell, coord = _locate(x, self.lo, self.cell_size, self.ncell, self.periodic, self.length, xf, u)
        return cell, coord, xf, u


def cell_order(x: np.ndarray, box: Box, radius: float) -> np.ndarray:
    """Permutation that sorts particles by cell (stable), for memory locality."""
    grid = CellGrid.fit(x, box, radius)
    cell = grid.locate(x)[0]
    order, _ = _counting_sort(cell, int(np.prod(grid.ncell)))
    return order


@nb.njit(cache=True, inline="always")
def _gap(d, u, cs):
    """Distance along one axis from a point at offset u in its cell (size cs) to the
    nearest point of the cell d cells away."""
    if d > 0:
        return d * cs - u
    if d < 0:
        return u + (-d - 1) * cs
    return 0.0


#: a passive particle's coordinate in the candidates' copy: no row is within R of it
FAR = 1e150


@nb.njit(cache=True, parallel=True)
def _sorted_copy(xf, order, passive):
    """The candidates' copy: positions in cell order, passive ones at FAR; and the slot
    of each particle in it (the inverse of ``order``)."""
    n, dim = xf.shape
    xs = np.empty((n, dim))
    slot = np.empty(n, np.int64)
    for s in nb.prange(n):
        j = order[s]
        slot[j] = s
        for k in range(dim):
            xs[s, k] = FAR if passive[j] else xf[j, k]
    return xs, slot


@nb.njit(cache=True, inline="always")
def _scan(xs, order, s0, s1, xr0, xr1, xr2, dim, r2max, nbr, i, cnt, cap):
    """Candidates s0..s1-1 of the cell-sorted copy against x_i (image-shifted): each is
    written at the next free slot of row i and kept by advancing the count past it
    (branch-free: about half the candidates are in range, a branch on the distance was
    mispredicted half the time). Returns the count. The slots run unsigned: Numba's
    wrap of a possibly negative index at each load was a fifth of the fill."""
    for s in range(nb.uint64(s0), nb.uint64(s1)):
        d = xr0 - xs[s, 0]
        r2 = d * d
        if dim > 1:
            d = xr1 - xs[s, 1]
            r2 += d * d
        if dim > 2:
            d = xr2 - xs[s, 2]
            r2 += d * d
        if cnt < cap:
            nbr[i, cnt] = order[s]
        cnt += r2 < r2max
    return cnt


@nb.njit(cache=True, parallel=True)
def _fill_list(xf, xs, order, slot, start, coord, u, cs, ncell, periodic, length, radius, reach,
               n_rows, nbr, count):
    """Neighbours of rows 0..n_rows-1 from sub-cells of size >= radius / reach.

    The stencil is +-reach cells per axis, pruned to the cells that can hold a point
    within ``radius``: a row of cells along the last axis is skipped when its distance
    in the other axes exceeds it, and trimmed to the reach that is left. The cells of a
    row are contiguous in the cell-sorted copy ``xs``, so the
    candidates stream through memory (the classic cell list scans 3^d cells of size R,
    27 R^3 in 3D, for a 4.19 R^3 sphere; this scans about 8 R^3).

    Periodic images without a test per candidate: positions ``xf`` / ``xs`` are folded
    into the box as the cells see them, so a cell reached across a periodic seam holds
    the image shifted by one box length, and the row's (or run's) shift is subtracted
    from x_i once. A periodic axis holds >= 3 reach cells, so the image within the
    stencil is the nearest one for every pair closer than R.

    Self and passive particles are excluded without a test per candidate: the run that
    holds row i's own slot ``slot[i]`` in the sorted copy is scanned in two parts around
    it, and passive particles sit at ``FAR`` in ``xs``."""
    n, dim = xf.shape
    cap = nbr.shape[1]
    r2max = radius * radius
    last = dim - 1
    span = 2 * reach + 1
    nrow = span ** last
    for i in range(n_rows, n):
        count[i] = 0
    # offsets along the row axes of every stencil row, decoded once, not by an integer
    # division and modulo per row and particle (3D fill 124 -> 117 ms, 64,000 particles)
    row_dk = np.empty((nrow, max(last, 1)), np.int64)
    for row in range(nrow):
        o = row
        for k in range(last):
            row_dk[row, k] = o % span - reach
            o //= span
    for i in nb.prange(n_rows):
        cnt = 0
        si = slot[i]
        xi0 = xf[i, 0]
        xi1 = xf[i, 1] if dim > 1 else 0.0
        xi2 = xf[i, 2] if dim > 2 else 0.0
        for row in range(nrow):
            # x_i less the image shift of this row's cells along the row axes
            xr0, xr1, xr2 = xi0, xi1, xi2
            base = 0
            g2 = 0.0
            ok = True
            for k in range(last):
                dk = row_dk[row, k]
                ck = coord[i, k] + dk
                if ck < 0 or ck >= ncell[k]:
                    if not periodic[k]:
                        ok = False
                        break
                    shift = length[k] if ck < 0 else -length[k]
                    ck = ck + ncell[k] if ck < 0 else ck - ncell[k]
                    if k == 0:
                        xr0 += shift
                    else:
                        xr1 += shift
                g = _gap(dk, u[i, k], cs[k])
                g2 += g * g
                base = base * ncell[k] + ck
            if not ok or g2 >= r2max:
                continue
            rem = math.sqrt(r2max - g2)
            dlo = 0
            while dlo > -reach and _gap(dlo - 1, u[i, last], cs[last]) < rem:
                dlo -= 1
            dhi = 0
            while dhi < reach and _gap(dhi + 1, u[i, last], cs[last]) < rem:
                dhi += 1
            base *= ncell[last]
            c = coord[i, last]
            nl = ncell[last]
            # the cells c+dlo..c+dhi of the row as at most two contiguous runs: a
            # periodic row that wraps is split at the seam, the run beyond it with its
            # image shift; a free row is clipped to the grid
            a0, a1, b0, b1 = c + dlo, c + dhi + 1, 0, 0
            bshift = 0.0
            if periodic[last]:
                if a0 < 0:
                    a0, b0, b1, bshift = 0, a0 + nl, nl, length[last]
                elif a1 > nl:
                    a1, b1, bshift = nl, a1 - nl, -length[last]
            else:
                a0 = max(a0, 0)
                a1 = min(a1, nl)
            for seg in range(2):
                if seg == 0:
                    s0, s1 = start[base + a0], start[base + a1]
                elif b1 > b0:
                    s0, s1 = start[base + b0], start[base + b1]
                    if last == 0:
                        xr0 += bshift
                    elif last == 1:
                        xr1 += bshift
                    else:
                        xr2 += bshift
                else:
                    break
                if s0 <= si < s1:
                    cnt = _scan(xs, order, s0, si, xr0, xr1, xr2, dim, r2max, nbr, i, cnt, cap)
                    cnt = _scan(xs, order, si + 1, s1, xr0, xr1, xr2, dim, r2max, nbr, i, cnt, cap)
                else:
                    cnt = _scan(xs, order, s0, s1, xr0, xr1, xr2, dim, r2max, nbr, i, cnt, cap)
        count[i] = cnt


@nb.njit(cache=True, inline="always")
def stencil_runs(ci, ui, cs, ncell, start, r2max, reach, runs):
    """The slot ranges ``runs[k] = (first, end)`` of the cell-sorted copy that can hold
    a point within sqrt(r2max) of a point in cell ``ci`` at offset ``ui`` (3D, free
    axes): :func:`_fill_list`'s stencil, its rows along the last axis pruned by their
    gap in the other two and trimmed to the reach left, each row one contiguous run.
    Returns the number of runs."""
    n = 0
    for d0 in range(-reach, reach + 1):
        c0 = ci[0] + d0
        if c0 < 0 or c0 >= ncell[0]:
            continue
        g0 = _gap(d0, ui[0], cs[0])
        for d1 in range(-reach, reach + 1):
            c1 = ci[1] + d1
            if c1 < 0 or c1 >= ncell[1]:
                continue
            g1 = _gap(d1, ui[1], cs[1])
            g2 = g0 * g0 + g1 * g1
            if g2 >= r2max:
                continue
            rem = math.sqrt(r2max - g2)
            dlo = 0
            while dlo > -reach and _gap(dlo - 1, ui[2], cs[2]) < rem:
                dlo -= 1
            dhi = 0
            while dhi < reach and _gap(dhi + 1, ui[2], cs[2]) < rem:
                dhi += 1
            base = (c0 * ncell[1] + c1) * ncell[2]
            runs[n, 0] = start[base + max(ci[2] + dlo, 0)]
            runs[n, 1] = start[base + min(ci[2] + dhi + 1, ncell[2])]
            n += 1
    return n


#: slots a scan of SortedCells.xs handles per vector step (8 float64 in two AVX2 registers)
LANES = 8


@dataclass
class SortedCells:
    """The cell list without a neighbour list (3D, free axes): the positions in cell
    order, one array per axis, so that a run of cells (:func:`stencil_runs`) is a
    contiguous scan that LLVM vectorises, and each cell's first slot. For passes over
    a few rows of a large set whose list would not fit in memory: the packing at the
    paper's dx, where a list of the moving particles alone (radius 3h + dx, capacity
    482 slots of 4 B) would take 29 GB: 566,562 rows, 1.09 GB, at dx = 0.1 mm, times
    27. Sorted by an O(N) counting sort; :meth:`refresh` sorts moved particles anew
    into the same grid and arrays, so that an iteration allocates nothing (fresh
    arrays of this size cost page faults, and the kernel's compaction of huge pages,
    on every build: the packing's list at 50 um, 7.2 M particles, took 1.50 s built
    and 0.145 s refreshed, benchmarks/packing_cells.py).

    ``xs`` ends in LANES slots at FAR, so that a scan may round a run up to a multiple
    of LANES, reading past the run's end (masked) without leaving the array: a run
    holds about 13 slots at R / 2 cells, and LLVM's vector body (4 lanes, unrolled
    twice) would leave about 40 % of them to its scalar remainder loop."""

    grid: CellGrid
    start: np.ndarray
    xs: np.ndarray      # (3, N + LANES): positions in slot order, then LANES at FAR
    coord: np.ndarray   # (N, 3): cell of each particle
    u: np.ndarray       # (N, 3): offset of each particle in its cell
    radius: float
    cell: np.ndarray    # (N,): linear cell of each particle (scratch of the sort)
    order: np.ndarray   # (N,): particle of each slot (scratch of the sort)

    #: cells per radius (as the list's SUBCELLS)
    reach = SUBCELLS

    @classmethod
    def build(cls, x: np.ndarray, radius: float) -> "SortedCells":
        lo, hi = _extent(x)
        box = Box.make(lo - 1e-9 * radius, hi + 1e-9 * radius, [False] * 3)
        grid = CellGrid.fit(x, box, radius, SUBCELLS, spans=True)
        n = len(x)
        xs = np.empty((3, n + LANES))
        xs[:, n:] = FAR
        cells = cls(grid, np.empty(int(np.prod(grid.ncell)) + 1, np.int64), xs, np.empty((n, 3), np.int64),
                    np.empty((n, 3)), radius, np.empty(n, np.int64), np.empty(n, np.int64))
        cells.refresh(x)
        return cells

    def refresh(self, x: np.ndarray) -> None:
        """Sort ``x`` (as many particles as at the build, moved) anew into the build's
        grid. A particle beyond the build's extent is counted in an edge cell, which
        keeps the runs exact (as in :meth:`CellGrid.fit`)."""
        if x.shape != (len(self.cell), 3):
            raise ValueError(f"SortedCells.refresh: {x.shape[0]} particles, the list was built for {len(self.cell)}")
        g = self.grid
        _sort_into(x, g.lo, g.cell_size, g.ncell, self.coord, self.u, self.cell, self.start, self.order, self.xs)


@nb.njit(cache=True)
def _extent(x):
    """Per-axis minimum and maximum of x (N, d) in one pass (numpy's axis-0 reductions
    of an (N, 3) array took 70 ms each at 1.8 M particles)."""
    lo = x[0].copy()
    hi = x[0].copy()
    for i in range(1, x.shape[0]):
        for k in range(x.shape[1]):
            lo[k] = min(lo[k], x[i, k])
            hi[k] = max(hi[k], x[i, k])
    return lo, hi


@nb.njit(cache=True, parallel=True)
def _sort_into(x, lo, cs, ncell, coord, u, cell, start, order, xs):
    """Counting sort of x (N, 3) by cell into the given arrays (free axes, clamped to
    the grid as :func:`_locate`): ``coord``, ``u`` and ``cell`` of each particle,
    ``start`` of each cell, and the positions in slot order into ``xs[:, :N]``."""
    n = x.shape[0]
    for i in nb.prange(n):
        c = 0
        for k in range(3):
            ck, u[i, k] = _axis_cell(x[i, k] - lo[k], cs[k], ncell[k])
            coord[i, k] = ck
            c = c * ncell[k] + ck
        cell[i] = c
    for c in nb.prange(start.size):
        start[c] = 0
    _counting_sort_into(cell, start, order)
    for s in nb.prange(n):
        j = order[s]
        for k in range(3):
            xs[k, s] = x[j, k]


@dataclass
class NeighbourList:
    """Neighbours (r < radius, self excluded) of each particle: ``nbr[i, :count[i]]``."""

    nbr: np.ndarray
    count: np.ndarray
    #: the array ``nbr`` is a view of (rows >= N): a later build may reuse its memory
    store: np.ndarray | None = None

    @property
    def n_pairs(self) -> int:
        return int(self.count.sum())


def estimate_capacity(dim: int, radius: float, dx: float) -> int:
    """Room for 1.8x the neighbours of a perfect lattice (compression, clustering)."""
    vol = {1: 2.0 * radius, 2: math.pi * radius**2, 3: 4.0 / 3.0 * math.pi * radius**3}[dim]
    return int(1.8 * vol / dx**dim) + 8


def build_neighbour_list(x: np.ndarray, box: Box, radius: float, capacity: int,
                         passive: np.ndarray | None = None, n_rows: int | None = None,
                         reuse: NeighbourList | None = None) -> NeighbourList:
    """Cell-list neighbour search, O(N); grows the capacity on overflow.

    ``passive`` (bool per particle) marks particles that have neighbours but are
    nobody's neighbour: the markers of permeable boundaries, which sense the flow
    without entering any sum. Only the first ``n_rows`` particles (default all) get
    neighbours; the others are neighbours only (an MPI rank's halo particles, whose
    own sums their owner computes: solver.parallel.halo). ``reuse``: a list nobody reads
    any more (the previous step's), whose memory is overwritten when it is large enough:
    faulting in a fresh (N, capacity) array cost 5 % of a 3D build (223 against 213 ms for
    the tiny nozzle's 90,483 particles, 1 thread)."""
    n_rows = len(x) if n_rows is None else n_rows
    if passive is None:
        passive = np.zeros(len(x), np.bool_)
    grid = CellGrid.fit(x, box, radius, SUBCELLS)
    cell, coord, xf, u = grid.locate(x)
    order, start = _counting_sort(cell, int(np.prod(grid.ncell)))
    xs, slot = _sorted_copy(xf, order, passive)
    n = len(x)
    while True:
        store = None if reuse is None else reuse.store
        if store is None or store.shape[0] < n or store.shape[1] != capacity:
            # headroom: inflow adds rows. Unsigned: Numba wraps a signed index that could
            # be negative at every j-indexed load; unsigned, the force and density-gradient
            # passes take 4-5 % less
            store = np.empty((n + n // 8, capacity), np.uint32)
        nbr = store[:n]
        count = np.empty(n, np.int32)
        _fill_list(xf, xs, order, slot, start, coord, u, grid.cell_size, grid.ncell, grid.periodic,
                   grid.length, radius, SUBCELLS, n_rows, nbr, count)
        most = int(count.max()) if len(count) else 0
        if most <= capacity:
            return NeighbourList(nbr, count, store)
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
