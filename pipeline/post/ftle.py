"""Finite-time Lyapunov exponent from particle positions matched by id (paper eq 11,
section 11, Figs 24-25; validation-data.md section 2.3).

For each fluid particle i present at t0 and at t1 = t0 + dt (forward) or
t0 - dt (backward), with neighbours N_i = {j : |X_j - X_i| <= radius} at t0:

    F_i = [sum_j x_ij (x) X_ij] . [sum_j X_ij (x) X_ij]^-1     (least squares, exact for affine maps)
    lambda_i = log(sigma_max(F_i)) / |t1 - t0|                  (eq 11)

X_ij = X_j - X_i at t0 and x_ij = x_j - x_i at t1; sigma_max is the largest
singular value (sqrt of the largest eigenvalue of C = F^T F). Particles with fewer
than ``dim`` neighbours, or whose neighbour moment matrix is singular, get NaN.
Neighbours are found with a cell list (cell = radius) and F is evaluated in a
Numba-parallel loop, so no neighbour list is stored.
"""

from __future__ import annotations

import math
import time as _time

import numba as nb
import numpy as np

from solver.io import read_snapshot
from solver.linalg import sym3_adjugate
from solver.particles import match_by_id

from .common import fluid_mask, h5_atomic, new_figure, savefig_atomic, snapshot_times
from .droplets import _lookup, build_cells


@nb.njit(cache=True, inline="always")
def _sym3_max_eig(a11, a22, a33, a12, a13, a23):
    """Largest eigenvalue of a symmetric 3x3 matrix (trigonometric method)."""
    p1 = a12 * a12 + a13 * a13 + a23 * a23
    q = (a11 + a22 + a33) / 3.0
    if p1 <= 1e-30 * (a11 * a11 + a22 * a22 + a33 * a33):
        return max(a11, max(a22, a33))
    p2 = (a11 - q) ** 2 + (a22 - q) ** 2 + (a33 - q) ** 2 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    b11, b22, b33 = (a11 - q) / p, (a22 - q) / p, (a33 - q) / p
    b12, b13, b23 = a12 / p, a13 / p, a23 / p
    r = 0.5 * (b11 * (b22 * b33 - b23 * b23) - b12 * (b12 * b33 - b23 * b13)
               + b13 * (b12 * b23 - b22 * b13))
    r = min(1.0, max(-1.0, r))
    return q + 2.0 * p * math.cos(math.acos(r) / 3.0)


@nb.njit(parallel=True, cache=True)
def _ftle_kernel(X0s, X1s, skey, keys, starts, dense, offsets, r2, inv_t, min_nb):
    n, dim = X0s.shape
    out = np.empty(n)
    for i in nb.prange(n):
        # A = sum x_ij X_ij^T (full), B = sum X_ij X_ij^T (symmetric); zero-padded to 3D
        A = np.zeros(9)
        B = np.zeros(6)  # b00 b11 b22 b01 b02 b12
        cnt = 0
        for o in range(len(offsets)):
            a, b = _lookup(keys, starts, dense, skey[i] + offsets[o])
            for j in range(a, b):
                if j == i:
                    continue
                X0 = X0s[j, 0] - X0s[i, 0]
                x0 = X1s[j, 0] - X1s[i, 0]
                X1 = X2 = x1 = x2 = 0.0
                if dim > 1:
                    X1 = X0s[j, 1] - X0s[i, 1]
                    x1 = X1s[j, 1] - X1s[i, 1]
                if dim > 2:
                    X2 = X0s[j, 2] - X0s[i, 2]
                    x2 = X1s[j, 2] - X1s[i, 2]
                if X0 * X0 + X1 * X1 + X2 * X2 > r2:
                    continue
                cnt += 1
                A[0] += x0 * X0
                A[1] += x0 * X1
                A[2] += x0 * X2
                A[3] += x1 * X0
                A[4] += x1 * X1
                A[5] += x1 * X2
                A[6] += x2 * X0
                A[7] += x2 * X1
                A[8] += x2 * X2
                B[0] += X0 * X0
                B[1] += X1 * X1
                B[2] += X2 * X2
                B[3] += X0 * X1
                B[4] += X0 * X2
                B[5] += X1 * X2
        if cnt < min_nb:
            out[i] = np.nan
            continue
        if dim < 3:
            B[2] = 1.0  # padded axes: identity, so F has a 1 there (ignored below)
        if dim < 2:
            B[1] = 1.0
        c00, c01, c02, c11, c12, c22, det = sym3_adjugate(B[0], B[3], B[4], B[1], B[5], B[2])
        if not (abs(det) > 1e-10 * abs(B[0] * B[1] * B[2])):
            out[i] = np.nan
            continue
        inv = np.array([c00, c01, c02, c01, c11, c12, c02, c12, c22]) / det
        F = np.zeros(9)
        for p in range(dim):
            for q in range(dim):
                s = 0.0
                for k in range(3):
                    s += A[3 * p + k] * inv[3 * k + q]
                F[3 * p + q] = s
        C = np.zeros(9)  # F^T F
        for p in range(3):
            for q in range(3):
                s = 0.0
                for k in range(3):
                    s += F[3 * k + p] * F[3 * k + q]
                C[3 * p + q] = s
        if dim == 3:
            lam = _sym3_max_eig(C[0], C[4], C[8], C[1], C[2], C[5])
        elif dim == 2:
            tr = C[0] + C[4]
            dd = C[0] - C[4]
            lam = 0.5 * tr + math.sqrt(0.25 * dd * dd + C[1] * C[1])
        else:
            lam = C[0]
        out[i] = 0.5 * math.log(lam) * inv_t if lam > 0 else -np.inf
    return out


def ftle_from_positions(X0: np.ndarray, X1: np.ndarray, dt: float, radius: float) -> np.ndarray:
    """lambda (eq 11) of each particle from its positions X0 (t0) and X1 (t0 + dt),
    same order; neighbours within ``radius`` at t0. ``dt`` may be negative (backward)."""
    X0 = np.ascontiguousarray(X0, np.float64)
    X1 = np.ascontiguousarray(X1, np.float64)
    n, dim = X0.shape
    if n == 0:
        return np.zeros(0)
    order, skey, keys, starts, dense, offsets = build_cells(X0, radius, half=False)
    lam = _ftle_kernel(X0[order], X1[order], skey, keys, starts, dense, offsets,
                       radius * radius, 1.0 / abs(dt), dim)
    out = np.empty(n)
    out[order] = lam
    return out


def plane_projection(x0, values, *, normal: int | None = None, offset: float = 0.0,
                     thickness: float | None = None, cell: float, bounds=None):
    """Mean of ``values`` per cell of a plane grid (for figures, Figs 24-25).

    3D: particles with |x0[:, normal] - offset| <= thickness / 2 binned on the two
    other coordinates; 2D: all particles. Returns (edges_a, edges_b, field (na, nb),
    axes); empty cells are NaN."""
    dim = x0.shape[1]
    if dim == 3:
        normal = 1 if normal is None else normal
        axes = [k for k in range(3) if k != normal]
        th = cell if thickness is None else thickness
        sel = np.abs(x0[:, normal] - offset) <= 0.5 * th
    else:
        axes = [0, 1][:dim]
        sel = np.ones(len(x0), bool)
    ok = sel & np.isfinite(values)
    pts = x0[ok][:, axes]
    if bounds is None:
        lo, hi = (pts.min(0), pts.max(0)) if len(pts) else (np.zeros(len(axes)), np.ones(len(axes)))
    else:
        lo, hi = np.asarray(bounds[0], float), np.asarray(bounds[1], float)
    # cells centred on lo + k cell, so a lattice of spacing ``cell`` fills one particle per cell
    edges = [lo[k] - 0.5 * cell + cell * np.arange(int(np.floor((hi[k] - lo[k]) / cell + 0.5)) + 2)
             for k in range(len(axes))]
    if len(axes) == 1:
        s, _ = np.histogram(pts[:, 0], edges[0], weights=values[ok])
        c, _ = np.histogram(pts[:, 0], edges[0])
        with np.errstate(invalid="ignore", divide="ignore"):
            return edges[0], None, np.where(c > 0, s / c, np.nan), axes
    s, _, _ = np.histogram2d(pts[:, 0], pts[:, 1], edges, weights=values[ok])
    c, _, _ = np.histogram2d(pts[:, 0], pts[:, 1], edges)
    with np.errstate(invalid="ignore", divide="ignore"):
        return edges[0], edges[1], np.where(c > 0, s / c, np.nan), axes


def _nearest_snapshot(times, t, what):
    k = int(np.argmin([abs(tt - t) for _, tt in times]))
    tt = [tt for _, tt in times]
    gap = np.diff(tt).min() if len(tt) > 1 else np.inf
    if abs(tt[k] - t) > 0.5 * gap + 1e-12 * max(1.0, abs(t)):
        raise ValueError(f"no snapshot near {what} = {t} (nearest at t = {tt[k]})")
    return times[k][0], tt[k]


def compute_ftle(rundir, *, t0: float, window: float, backward: bool = False,
                 radius: float | None = None, phases=None):
    """FTLE of the run between the snapshots nearest t0 and t0 +- window.

    Returns (ids, x0, ftle, info). ``radius`` defaults to 1.5 dx."""
    times = snapshot_times(rundir)
    p0, ta = _nearest_snapshot(times, t0, "t0")
    p1, tb = _nearest_snapshot(times, t0 - window if backward else t0 + window, "t0 +- window")
    if p0 == p1:
        raise ValueError("t0 and t0 +- window select the same snapshot")
    ps0, a0 = read_snapshot(p0)
    s0 = fluid_mask(ps0, phases)
    ids0, X0 = ps0.id[s0], ps0.x[s0]
    dx = float(a0["dx"])
    del ps0
    ps1, _ = read_snapshot(p1)
    s1 = fluid_mask(ps1, phases)
    i0, i1 = match_by_id(ids0, ps1.id[s1])
    X1 = ps1.x[s1][i1]
    del ps1
    ids, X0 = ids0[i0], X0[i0]
    r = 1.5 * dx if radius is None else radius
    lam = ftle_from_positions(X0, X1, tb - ta, r)
    return ids, X0, lam, dict(t0=ta, t1=tb, dt=tb - ta, dx=dx, radius=r, backward=backward,
                              n_matched=len(ids))


def write_ftle(rundir, out, *, t0: float, window: float, backward: bool = False,
               radius: float | None = None, phases=None, normal: int | None = None,
               offset: float = 0.0, cell: float | None = None, png=None) -> dict:
    """``airblast ftle``: per particle id, x0, ftle and the plane-grid projection into ``out``."""
    tic = _time.perf_counter()
    ids, x0, lam, info = compute_ftle(rundir, t0=t0, window=window, backward=backward,
                                      radius=radius, phases=phases)
    cell = info["dx"] if cell is None else cell
    ea, eb, fld, axes = plane_projection(x0, lam, normal=normal, offset=offset, cell=cell)
    with h5_atomic(out) as h5:
        h5["id"] = ids
        h5["x0"] = x0
        h5["x0"].attrs["unit"] = "m"
        h5["ftle"] = lam
        h5["ftle"].attrs["unit"] = "1/s"
        g = h5.create_group("plane")
        g["edges_a"] = ea
        if eb is not None:
            g["edges_b"] = eb
        g["ftle"] = fld
        g.attrs.update(axes=axes, offset=offset, cell=cell, normal=-1 if normal is None else normal)
        h5.attrs.update(**info)
    if png is not None and eb is not None:
        fig, ax = new_figure(figsize=(6, 4))
        im = ax.pcolormesh(ea, eb, fld.T, shading="flat", cmap="viridis")
        fig.colorbar(im, ax=ax, label=("backward" if backward else "forward") + " FTLE [1/s]")
        ax.set_aspect("equal")
        ax.set_xlabel(f"x{axes[0]} [m]"), ax.set_ylabel(f"x{axes[1]} [m]")
        savefig_atomic(fig, png)
    fin = lam[np.isfinite(lam)]
    return dict(info, n_nan=int(len(lam) - len(fin)),
                ftle_mean=float(fin.mean()) if len(fin) else math.nan,
                ftle_max=float(fin.max()) if len(fin) else math.nan,
                wall_s=_time.perf_counter() - tic)
