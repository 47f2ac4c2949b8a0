"""Vectorised geometric queries on closed triangle meshes (numba): inside tests by
the winding number along +z rays, lattice filling by column scan-lines, closest
triangle (unsigned distance) through a uniform bin grid, and ray casts.

The column scan is the classic scan-line voxelisation: every triangle is
rasterised onto the lattice columns (x_i, y_j) its xy-projection covers; the
crossings of one column, sorted by z and summed with the sign of the face normal
(+1 entering, -1 leaving), give the winding number on every z interval. Cost is
O(triangles x columns they cover + particles), independent of the mesh size per
particle. Degenerate hits (a column through an edge or vertex) are avoided by a
fixed sub-round-off shift of the column coordinates (1e-7 dx), so the result is
deterministic.

References
----------
Nooruddin & Turk (2003), Simplification and repair of polygonal models using
volumetric techniques, IEEE TVCG 9(2) (ray-parity voxelisation);
Ericson (2005), Real-Time Collision Detection, section 5.1.5 (closest point on a
triangle); Moeller & Trumbore (1997), J. Graphics Tools 2(1) (ray-triangle).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

SHIFT = (1.234567e-7, 2.718281e-7)


@nb.njit(cache=True)
def _column_hits(tri, ox, oy, dx, nx, ny, count_only, col, zs, sg):
    n = 0
    sx, sy = 1.234567e-7 * dx, 2.718281e-7 * dx
    for t in range(tri.shape[0]):
        ax, ay, az = tri[t, 0, 0], tri[t, 0, 1], tri[t, 0, 2]
        bx, by, bz = tri[t, 1, 0], tri[t, 1, 1], tri[t, 1, 2]
        cx, cy, cz = tri[t, 2, 0], tri[t, 2, 1], tri[t, 2, 2]
        area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        if area == 0.0:
            continue
        i0 = max(0, int(math.floor((min(ax, bx, cx) - ox) / dx - 0.5)))
        i1 = min(nx - 1, int(math.ceil((max(ax, bx, cx) - ox) / dx - 0.5)))
        j0 = max(0, int(math.floor((min(ay, by, cy) - oy) / dx - 0.5)))
        j1 = min(ny - 1, int(math.ceil((max(ay, by, cy) - oy) / dx - 0.5)))
        for i in range(i0, i1 + 1):
            px = ox + (i + 0.5) * dx + sx
            for j in range(j0, j1 + 1):
                py = oy + (j + 0.5) * dy_(dx) + sy
                w0 = (bx - px) * (cy - py) - (by - py) * (cx - px)
                w1 = (cx - px) * (ay - py) - (cy - py) * (ax - px)
                w2 = (ax - px) * (by - py) - (ay - py) * (bx - px)
                if area > 0:
                    ok = w0 >= 0 and w1 >= 0 and w2 >= 0
                else:
                    ok = w0 <= 0 and w1 <= 0 and w2 <= 0
                if not ok:
                    continue
                if not count_only:
                    col[n] = i * ny + j
                    zs[n] = (w0 * az + w1 * bz + w2 * cz) / area
                    sg[n] = -1 if area > 0 else 1   # normal_z > 0: leaving (-1)
                n += 1
    return n


@nb.njit(cache=True, inline="always")
def dy_(dx):
    return dx


def column_crossings(tri: np.ndarray, origin, dx: float, nx: int, ny: int):
    """Sorted crossings of every lattice column with the surface: column index,
    z, winding increment (+1 entering, -1 leaving)."""
    tri = np.ascontiguousarray(tri, np.float64)
    dummy_i, dummy_f, dummy_s = np.empty(0, np.int64), np.empty(0), np.empty(0, np.int8)
    n = _column_hits(tri, origin[0], origin[1], dx, nx, ny, True, dummy_i, dummy_f, dummy_s)
    col, zs, sg = np.empty(n, np.int64), np.empty(n), np.empty(n, np.int8)
    _column_hits(tri, origin[0], origin[1], dx, nx, ny, False, col, zs, sg)
    order = np.lexsort((zs, col))
    return col[order], zs[order], sg[order]


@nb.njit(cache=True)
def _fill_counts(col, zs, sg, oz, dx, nz, ncol, out_start, out_k, count_only):
    """Lattice indices k (z_k = oz + (k + 0.5) dx) with winding > 0 per column."""
    n = 0
    m = col.size
    a = 0
    while a < m:
        c = col[a]
        b = a
        while b < m and col[b] == c:
            b += 1
        w = 0
        for s in range(a, b - 1):
            w += sg[s]
            if w > 0:
                k0 = max(0, int(math.ceil((zs[s] - oz) / dx - 0.5)))
                k1 = min(nz - 1, int(math.floor((zs[s + 1] - oz) / dx - 0.5)))
                for k in range(k0, k1 + 1):
                    if not count_only:
                        out_start[n] = c
                        out_k[n] = k
                    n += 1
        a = b
    return n


def lattice_inside(tri: np.ndarray, origin, dx: float, shape) -> np.ndarray:
    """Flat indices (i * ny + j) * nz + k of the cell-centred lattice points
    origin + (ijk + 0.5) dx inside the closed surface ``tri`` (winding > 0), sorted."""
    nx, ny, nz = (int(s) for s in shape)
    col, zs, sg = column_crossings(tri, origin, dx, nx, ny)
    e_i, e_k = np.empty(0, np.int64), np.empty(0, np.int64)
    n = _fill_counts(col, zs, sg, origin[2], dx, nz, nx * ny, e_i, e_k, True)
    c, k = np.empty(n, np.int64), np.empty(n, np.int64)
    _fill_counts(col, zs, sg, origin[2], dx, nz, nx * ny, c, k, False)
    return c * nz + k


def lattice_points(flat: np.ndarray, origin, dx: float, shape) -> np.ndarray:
    nx, ny, nz = shape
    k = flat % nz
    ij = flat // nz
    i, j = ij // ny, ij % ny
    out = np.empty((len(flat), 3))
    out[:, 0] = origin[0] + (i + 0.5) * dx
    out[:, 1] = origin[1] + (j + 0.5) * dx
    out[:, 2] = origin[2] + (k + 0.5) * dx
    return out


# ---------------------------------------------------------------- bin grids
class TriGrid:
    """Uniform 3D bins of size ``cell``; each triangle is listed in every bin whose
    centre is closer to it than ``reach`` + half the bin diagonal (a conservative
    sphere test: every point of the bin closer than ``reach`` to the triangle is
    covered), so a point's own bin lists every triangle closer than ``reach``. The
    distance test, rather than the triangle's bounding box, keeps long slanted
    triangles out of the bins they only overlap by their box."""

    def __init__(self, tri: np.ndarray, cell: float, reach: float):
        self.tri = np.ascontiguousarray(tri, np.float64)
        lo = self.tri.reshape(-1, 3).min(0) - reach - cell
        hi = self.tri.reshape(-1, 3).max(0) + reach + cell
        self.lo, self.cell = lo, float(cell)
        self.n = np.maximum(1, np.ceil((hi - lo) / cell)).astype(np.int64)
        self.start, self.items = _bin_tris(self.tri, lo, cell, self.n, reach)
        self.ball = bounding_balls(self.tri)


def bounding_balls(tri: np.ndarray) -> np.ndarray:
    """Centroid and radius (to the farthest vertex, widened by 1e-9 against round-off)
    of each triangle, (n, 4): |p - centroid| - radius is a lower bound of p's distance
    to the triangle, which lets :func:`closest_of_items` skip most of a list."""
    ctr = tri.mean(axis=1)
    r = np.sqrt(((tri - ctr[:, None, :]) ** 2).sum(-1).max(-1))
    return np.ascontiguousarray(np.column_stack([ctr, r * (1.0 + 1e-9)]))


@nb.njit(cache=True)
def _bin_tris(tri, lo, cell, nb3, reach):
    m = tri.shape[0]
    ncell = nb3[0] * nb3[1] * nb3[2]
    cnt = np.zeros(ncell + 1, np.int64)
    r2 = (reach + 0.5 * math.sqrt(3.0) * cell) ** 2
    ctr = np.empty(3)
    for pas in range(2):
        if pas == 1:
            for c in range(ncell):
                cnt[c + 1] += cnt[c]
            fill = cnt[:-1].copy()
            items = np.empty(cnt[ncell], np.int64)
        for t in range(m):
            i0 = np.empty(3, np.int64)
            i1 = np.empty(3, np.int64)
            for k in range(3):
                a = min(tri[t, 0, k], tri[t, 1, k], tri[t, 2, k]) - reach
                b = max(tri[t, 0, k], tri[t, 1, k], tri[t, 2, k]) + reach
                i0[k] = max(0, int((a - lo[k]) / cell))
                i1[k] = min(nb3[k] - 1, int((b - lo[k]) / cell))
            for a in range(i0[0], i1[0] + 1):
                for b in range(i0[1], i1[1] + 1):
                    for c in range(i0[2], i1[2] + 1):
                        ctr[0] = lo[0] + (a + 0.5) * cell
                        ctr[1] = lo[1] + (b + 0.5) * cell
                        ctr[2] = lo[2] + (c + 0.5) * cell
                        if dist2_to_triangle(ctr, tri, t) > r2:
                            continue
                        cid = (a * nb3[1] + b) * nb3[2] + c
                        if pas == 0:
                            cnt[cid + 1] += 1
                        else:
                            items[fill[cid]] = t
                            fill[cid] += 1
    return cnt, items


@nb.njit(cache=True, inline="always")
def closest_on_triangle(p, tri, t):
    """Closest point (x, y, z) to p on triangle tri[t] (Ericson 2005, 5.1.5), in
    scalars: the array form allocated a temporary per difference, which made this,
    the inner loop of every distance query, allocation-bound."""
    ax, ay, az = tri[t, 0, 0], tri[t, 0, 1], tri[t, 0, 2]
    abx, aby, abz = tri[t, 1, 0] - ax, tri[t, 1, 1] - ay, tri[t, 1, 2] - az
    acx, acy, acz = tri[t, 2, 0] - ax, tri[t, 2, 1] - ay, tri[t, 2, 2] - az
    px, py, pz = p[0] - ax, p[1] - ay, p[2] - az
    d1 = abx * px + aby * py + abz * pz
    d2 = acx * px + acy * py + acz * pz
    if d1 <= 0 and d2 <= 0:
        return ax, ay, az
    # b - p relations from a's: bp = ap - ab, cp = ap - ac
    abab = abx * abx + aby * aby + abz * abz
    abac = abx * acx + aby * acy + abz * acz
    acac = acx * acx + acy * acy + acz * acz
    d3 = d1 - abab
    d4 = d2 - abac
    if d3 >= 0 and d4 <= d3:
        return ax + abx, ay + aby, az + abz
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz
    d5 = d1 - abac
    d6 = d2 - acac
    if d6 >= 0 and d5 <= d6:
        return ax + acx, ay + acy, az + acz
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz
    va = d3 * d6 - d5 * d4
    if va <= 0 and (d4 - d3) >= 0 and (d5 - d6) >= 0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return ax + abx + w * (acx - abx), ay + aby + w * (acy - aby), az + abz + w * (acz - abz)
    den = 1.0 / (va + vb + vc)
    v = vb * den
    w = vc * den
    return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w


@nb.njit(cache=True, inline="always")
def dist2_to_triangle(p, tri, t):
    """Squared distance from p to triangle tri[t]."""
    cx, cy, cz = closest_on_triangle(p, tri, t)
    return (p[0] - cx) ** 2 + (p[1] - cy) ** 2 + (p[2] - cz) ** 2


@nb.njit(cache=True, inline="always")
def bin_of(p, lo, cell, nb3):
    """Linear index of the TriGrid bin holding point p, -1 outside the grid."""
    cid = 0
    for k in range(3):
        ck = int((p[k] - lo[k]) / cell)
        if ck < 0 or ck >= nb3[k]:
            return -1
        cid = cid * nb3[k] + ck
    return cid


@nb.njit(cache=True, inline="always")
def closest_of_items(tri, ball, items, s0, s1, p, best, bt, bc):
    """The nearest of triangles items[s0:s1] to p if nearer than ``best``:
    (distance, triangle), its closest point written into ``bc``; else (best, bt).
    A triangle whose bounding ball (:func:`bounding_balls`) is farther than the best
    so far is skipped: it cannot be nearer, so the result is the full scan's."""
    b2 = best * best
    b = best
    for s in range(s0, s1):
        t = items[s]
        e2 = (p[0] - ball[t, 0]) ** 2 + (p[1] - ball[t, 1]) ** 2 + (p[2] - ball[t, 2]) ** 2
        if e2 > (b + ball[t, 3]) ** 2:
            continue
        cx, cy, cz = closest_on_triangle(p, tri, t)
        d2 = (p[0] - cx) ** 2 + (p[1] - cy) ** 2 + (p[2] - cz) ** 2
        if d2 < b2:
            b2, bt = d2, t
            b = math.sqrt(d2)
            bc[0], bc[1], bc[2] = cx, cy, cz
    return (b if bt >= 0 else best), bt


@nb.njit(cache=True, parallel=True)
def _closest(tri, ball, lo, cell, nb3, start, items, pts, dmax, out_d, out_t, out_c):
    for q in nb.prange(pts.shape[0]):
        p = pts[q]
        best = dmax
        bt = -1
        out_c[q] = 0.0
        cid = bin_of(p, lo, cell, nb3)
        if cid >= 0:
            best, bt = closest_of_items(tri, ball, items, start[cid], start[cid + 1], p, best, bt, out_c[q])
        out_d[q] = best
        out_t[q] = bt


def closest(grid: TriGrid, pts: np.ndarray, dmax: float):
    """Distance (capped at ``dmax``; must be <= the grid's reach), closest triangle
    (-1 if none within dmax) and closest point for each point."""
    pts = np.ascontiguousarray(pts, np.float64)
    d = np.empty(len(pts))
    t = np.empty(len(pts), np.int64)
    c = np.empty((len(pts), 3))
    _closest(grid.tri, grid.ball, grid.lo, grid.cell, grid.n, grid.start, grid.items, pts, dmax, d, t, c)
    return d, t, c


@nb.njit(cache=True, inline="always")
def _ray_crossing(tri, t, px, py, pz):
    """Signed crossing of triangle t by the +z ray from (px, py, pz): -1 or +1 by the
    triangle's xy orientation where the ray passes through it above the point, else 0."""
    ax, ay = tri[t, 0, 0], tri[t, 0, 1]
    bx, by = tri[t, 1, 0], tri[t, 1, 1]
    cx, cy = tri[t, 2, 0], tri[t, 2, 1]
    if px < min(ax, bx, cx) or px > max(ax, bx, cx) or py < min(ay, by, cy) or py > max(ay, by, cy):
        return 0
    area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if area == 0.0:
        return 0
    w0 = (bx - px) * (cy - py) - (by - py) * (cx - px)
    w1 = (cx - px) * (ay - py) - (cy - py) * (ax - px)
    w2 = (ax - px) * (by - py) - (ay - py) * (bx - px)
    if area > 0:
        ok = w0 >= 0 and w1 >= 0 and w2 >= 0
    else:
        ok = w0 <= 0 and w1 <= 0 and w2 <= 0
    if not ok:
        return 0
    z = (w0 * tri[t, 0, 2] + w1 * tri[t, 1, 2] + w2 * tri[t, 2, 2]) / area
    if z > pz:
        return -1 if area > 0 else 1
    return 0


@nb.njit(cache=True, parallel=True)
def _winding_points(tri, pts, out):
    """Brute-force +z ray winding number (for modest point counts)."""
    for q in nb.prange(pts.shape[0]):
        px, py, pz = pts[q, 0] + 1.234567e-13, pts[q, 1] + 2.718281e-13, pts[q, 2]
        w = 0
        for t in range(tri.shape[0]):
            w += _ray_crossing(tri, t, px, py, pz)
        out[q] = w


def contains(tri: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Inside test of arbitrary points: winding number along +z (sign-corrected so
    that a closed, outward-oriented surface gives True inside)."""
    out = np.empty(len(pts), np.int64)
    _winding_points(np.ascontiguousarray(tri, np.float64), np.ascontiguousarray(pts, np.float64), out)
    return out < 0


@nb.njit(cache=True, parallel=True)
def _ray_exit(tri, org, dirs, out):
    """Largest hit distance t>0 of each ray before winding returns to zero is not
    tracked here: returns the *first* hit distance (inf if none)."""
    for q in nb.prange(org.shape[0]):
        o = org[q]
        d = dirs[q]
        best = np.inf
        for t in range(tri.shape[0]):
            e1 = tri[t, 1] - tri[t, 0]
            e2 = tri[t, 2] - tri[t, 0]
            pv = np.cross(d, e2)
            det = e1 @ pv
            if abs(det) < 1e-30:
                continue
            inv = 1.0 / det
            tv = o - tri[t, 0]
            u = (tv @ pv) * inv
            if u < 0 or u > 1:
                continue
            qv = np.cross(tv, e1)
            v = (d @ qv) * inv
            if v < 0 or u + v > 1:
                continue
            s = (e2 @ qv) * inv
            if s > 0 and s < best:
                best = s
        out[q] = best


def first_hit(tri, origins, directions) -> np.ndarray:
    """Distance along each ray to the first triangle hit (Moeller-Trumbore)."""
    out = np.empty(len(origins))
    _ray_exit(np.ascontiguousarray(tri, np.float64), np.ascontiguousarray(origins, np.float64),
              np.ascontiguousarray(directions, np.float64), out)
    return out


@nb.njit(cache=True)
def _bin2d(tri, lo, cell, n0, n1):
    m = tri.shape[0]
    cnt = np.zeros(n0 * n1 + 1, np.int64)
    for pas in range(2):
        if pas == 1:
            for c in range(n0 * n1):
                cnt[c + 1] += cnt[c]
            fill = cnt[:-1].copy()
            items = np.empty(cnt[n0 * n1], np.int64)
        for t in range(m):
            a0 = max(0, int((min(tri[t, 0, 0], tri[t, 1, 0], tri[t, 2, 0]) - lo[0]) / cell))
            a1 = min(n0 - 1, int((max(tri[t, 0, 0], tri[t, 1, 0], tri[t, 2, 0]) - lo[0]) / cell))
            b0 = max(0, int((min(tri[t, 0, 1], tri[t, 1, 1], tri[t, 2, 1]) - lo[1]) / cell))
            b1 = min(n1 - 1, int((max(tri[t, 0, 1], tri[t, 1, 1], tri[t, 2, 1]) - lo[1]) / cell))
            for a in range(a0, a1 + 1):
                for b in range(b0, b1 + 1):
                    cid = a * n1 + b
                    if pas == 0:
                        cnt[cid + 1] += 1
                    else:
                        items[fill[cid]] = t
                        fill[cid] += 1
    return cnt, items


@nb.njit(cache=True, parallel=True)
def _winding_binned(tri, lo, cell, n0, n1, start, items, pts, out):
    for q in nb.prange(pts.shape[0]):
        px, py, pz = pts[q, 0] + 1.234567e-13, pts[q, 1] + 2.718281e-13, pts[q, 2]
        a = int((px - lo[0]) / cell)
        b = int((py - lo[1]) / cell)
        w = 0
        if 0 <= a < n0 and 0 <= b < n1:
            cid = a * n1 + b
            for s in range(start[cid], start[cid + 1]):
                w += _ray_crossing(tri, items[s], px, py, pz)
        out[q] = w


def contains_binned(tri: np.ndarray, pts: np.ndarray, cell: float | None = None) -> np.ndarray:
    """:func:`contains` through a 2D (xy) bin grid of the triangles: for many points."""
    tri = np.ascontiguousarray(tri, np.float64)
    pts = np.ascontiguousarray(pts, np.float64)
    lo = tri.reshape(-1, 3).min(0)
    hi = tri.reshape(-1, 3).max(0)
    if cell is None:
        cell = max(float(np.sqrt(np.prod(hi[:2] - lo[:2]) / max(len(tri), 1))) * 2, 1e-12)
    n0 = max(1, int(np.ceil((hi[0] - lo[0]) / cell)) + 1)
    n1 = max(1, int(np.ceil((hi[1] - lo[1]) / cell)) + 1)
    start, items = _bin2d(tri, lo, cell, n0, n1)
    out = np.empty(len(pts), np.int64)
    _winding_binned(tri, lo, cell, n0, n1, start, items, pts, out)
    return out < 0
