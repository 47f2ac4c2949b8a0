"""Particle packing of the wall particles and the fluid layers next to the walls,
each inside its own volume, so that the wall surface is not aliased by the
lattice's staircase (Dauch et al. 2017, CAD2SPH; paper section 3).

Method: the particle packing of Colagrossi et al. (2012) with the frozen outer
particles and the surface-projected boundary layer of Negi & Ramachandran (2021),
run as one coupled body of fluid and wall particles (the "complex" relaxation of
SPHinXsys, Zhu, Zhang & Adams 2021). What each rule was measured to do, on the test
meshes, the tiny nozzle and the paper geometry, and the variants tried and dropped,
are in docs/packing.md.

* **Force.** A uniform repulsive background pressure gives the acceleration
  -(p_b / rho) sum_j V_j grad_i W_ij = -p_b grad Gamma_i with Gamma_i = sum_j V_j W_ij,
  which moves particles down the gradient of the kernel sum until it is uniform.
  Colagrossi's damped dynamics du/dt = -p_b grad Gamma - beta u, integrated with one
  Euler step per iteration, is the heavy-ball iteration

      u_i <- mu u_i - alpha h^2 grad Gamma_i,    r_i <- r_i + u_i,

  with mu = 1 - beta dt (``momentum``) and alpha = p_b dt^2 / h^2 (``alpha``); mu = 0
  is the SPHinXsys relaxation step dr = -alpha h^2 grad Gamma. The solver's kernel
  (``solver.kernels``) and cell list (``solver.neighbours.SortedCells``, sorted anew
  in place each iteration and walked without a stored neighbour list) are used.
* **Who moves.** Fluid closer than ``band`` (default R + dx) to a wall face and wall
  particles closer than R - dx; everything else is frozen (Negi's frozen
  container: the interior fluid lattice, the outermost wall layer, the markers and
  buffers of the permeable patches with the wall beside the buffers, beyond the
  patch's plane, since the inflow copies the buffers upstream and so keeps their
  lattice, and the empty lattice points beyond the shell, added for the packing
  only). Frozen particles complete every moving particle's kernel support, so no
  free surface drives the packing. The band is one layer wider than the wall's
  support R (= 3h), so that where it meets the frozen lattice one more layer shares
  what is left of the surface layers' uneven spread. The movers within R + 2 dx of a
  patch keep at least half their distance to its plane (they slide along it and
  never reach the buffers).
* **Surface layer (Negi & Ramachandran 2021, boundary particles).** The slab
  within dx of a wall face holds one layer's worth of volume per area (dx^-2) on
  each side; its members (below, "Members") are projected onto the surface offset
  by dx/2 on their own side and slide along it (pinned phase);
  the other moving particles are kept at >= dx/2 from the surface (SPHinXsys
  surface bounding). Where the volume is thinner than dx the offset is limited to
  the medial surface: along the ray from the closest surface point, the largest
  offset s <= dx/2 at which that point is still the closest (bisection), so a
  particle is never pushed through the opposite face.
* **Sides of the surface layer (error diffusion).** The lattice cut gives the
  fluid next to a flat face the wrong number of particles per area, by up to half
  a layer: constant over a facet parallel to a lattice plane, a moire of period
  dx / sin(angle) otherwise; the wall side has the opposite error. Relaxation could
  even it out only by moving particles several dx along the wall, and more
  iterations do not. So the sides are re-chosen before the iterations: each mover
  whose lattice cube reaches the slab within dx of the surface gets the fraction phi
  of its cube on the fluid side of its closest face (the exact cube-plane volume),
  and 1-bit error diffusion of phi (Floyd & Steinberg's idea, in one dimension)
  along the particles of each face in Z (Morton) order makes a layer member that
  the face cuts fluid where the carried sum reaches 1/2, while the others keep their
  side and carry their error on. The fluid count of any run of that order then
  equals its fluid volume / dx^3 to within about one particle, and a ball is
  covered by a few runs (a raster order needs one per row, and the rows' errors
  add up). A particle whose side changes jumps across its face to the offset dx/2
  on the other side (LAND_SHIFT dx beside its mirror point, which on a facet
  parallel to a lattice plane is another particle's place) and takes that side's
  kind (and the phase, mass and density of its nearest new neighbour); only where
  both offsets are at dx/2 from every face ("clean": not in a wall thinner than dx
  nor in a corner).
* **Members of the surface layer.** The simplest members are the lattice points
  within dx of a face (``members=False``, ``airblast pack --members distance``).
  Those hold the slab's two layers per area only on average over a moire: next to
  a face parallel to a (110) plane three planes or two lie in the slab (2.12 or
  1.41 layers per area) along the whole face, and with a lattice
  plane on a (100) face the planes at +-dx are in or out by round-off (3 or 1
  layers). The projection then stacks a fraction of a layer too many or too few at
  dx/2, which no relaxation spreads evenly while the layer is held there (a
  one-dimensional model of the layers with the quintic kernel at h = dx leaves kernel
  sums off by 2.5e-2 for a (100) face 0.1 dx off the half-way position). By default
  (``members=True``, ``airblast pack --members dithered``), at walls at least
  THIN_WALL dx thick, the members are chosen like the sides: every mover whose
  lattice cube reaches into the slab (closer than SLAB_REACH dx) gets the fraction w
  of its cube inside it, and error diffusion of w in the same order makes it a
  member where the carried sum reaches 1/2, so that the layer holds the slab's
  volume / dx^3 in any run of the order. A member farther than dx jumps to its
  offset point (beside it, like the particles that change sides), a particle within
  dx that is not one is an ordinary mover, and the sides are dithered among the
  members. A particle beyond dx whose offset point is not clean stays out, its share
  carried on; one within dx that cannot change sides (at a facet edge, in a corner)
  is in the members' error diffusion and keeps its side; the sides' error diffusion
  stays over the particles with both offsets clean (a cube at a thin wall or in a
  corner has other faces than its closest one, so phi is not its fluid fraction).
  At thinner walls the members stay the particles within dx: there a cube beyond one
  face's slab lies in the other's, and the free thin-wall layers (below) settle what
  is left. At the paper's dx they take 184 iterations instead of 153 and meet the
  near-wall targets there (kernel sums within 1e-2), which the members by distance
  miss by 4.5x; the whole command took 22 min 55 s against 19 min 49 s by distance
  (2026-12-25; docs/packing.md, "Scale").
* **No escapes by construction.** A particle's step is capped at half its
  distance to the wall surface and the projection moves along the ray from the
  closest surface point up to the medial surface, so no particle can cross a
  wall face (the jumps above land at dx/2 from every face and every permeable
  patch); its displacement from its reference point (the lattice point, or where
  it jumped to) is capped at DISP_CAP dx, so a wall particle (reference < R - dx
  from the surface) stays inside the shell (outer surface >= R away). The exact
  inside tests at the end count what left its volume anyway (``escaped``).
* **Two phases.** Pinned: the layer is held on its offset surface while it slides
  into an even spread. Released: each layer particle is then only pulled the
  fraction ``pull`` of the way back to its offset per iteration (a spring) and
  pushed fully out where nearer than it, so the layers settle where their kernel
  sums are even. ``floor`` (in units of dx/2; 1, the offset itself, by default)
  lets a released particle rest anywhere between floor dx/2 and dx/2.
* **Thin walls** (``floor_thin``, ``pull_thin``). A wall thinner than THIN_WALL dx
  has the surface layers of both its faces within one support, and its lattice
  holds t / dx layers per area for a thickness t (the tiny nozzle's slanted 2-dx
  walls are 1.79 dx thick: two layers held at dx/2 from their faces are 0.79 dx
  apart). So once released, the layers on both faces of such a wall (found by the
  medial test at THIN_WALL dx / 2 into the wall along the face normal) are free
  (pull_thin 0) between dx/4 (floor_thin 0.5) and their medial surface.
* **When a phase ends.** When the RMS displacement of the movers in one iteration,
  after projection, is below ``tol`` dx (pinned; ``tol_released`` released), or when
  the residual h |grad Gamma| (RMS) fell by less than the fraction ``stall`` over the
  last ``window`` iterations of the phase (0 switches this off), or at max_iter / 2
  (pinned). The displacement alone is not enough: particles keep migrating slowly
  along the walls while the residual decays by 1-2 % per 20 iterations, with little
  change in the kernel sums.

Quality (before and after): kernel sum Gamma / Gamma_lattice - 1 (spread; max, RMS,
mean and 99.99th percentile, and where the max sits: its position, distance to the wall
and what is in its support) in the fluid interior (the fluid beyond R from the wall that
the packing can disturb: the movers there and the frozen fluid within 3h + dx of a mover's
lattice point or within 3h of a particle that changed sides), in the fluid within
R of the wall and in the first wall layer, each without the particles within R + 2
dx of a permeable patch, which form their own group (``near_permeable``: fluid and
first wall layer beside the lattice buffers); zero-order residual h |sum_j V_j grad
W_ij|; distance of the first wall and fluid layers to the CAD surface relative to
dx/2 (``surface_dist_minus_half_dx_rms``, all particles; ``..._rms_thick`` without
the particles on a medial surface of a wall thinner than dx); the particles that
left their volume (exact inside tests).

References
----------
Dauch, Okraschevski, Keller, Braun, Wieth, Chaussonnet, Koch, Bauer (2017),
Preprocessing workflow for the initialization of SPH predictions based on
arbitrary CAD models, 12th SPHERIC Workshop (CAD2SPH packing of the wall volume);
Colagrossi, Bouscasse, Antuono & Marrone (2012), Comput. Phys. Commun. 183, 1641;
Negi & Ramachandran (2021), Algorithms for uniform particle initialization in
domains with complex boundaries, Comput. Phys. Commun. 265, 108008;
Zhu, Zhang & Adams (2021), CAD-compatible body-fitted particle generator,
J. Comput. Phys. 426, 109916 (SPHinXsys level-set relaxation, surface bounding);
Floyd & Steinberg (1976), An adaptive algorithm for spatial greyscale, Proc. SID
17, 75 (error diffusion);
validation-data.md sections 0.1 and 3.5 (targets).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from solver.kernels import get_kernel, kernel_dw, kernel_w
from solver.neighbours import LANES, SortedCells, n_row_chunks, row_chunk, stencil_runs
from solver.particles import Kind, ParticleSet

from .inside import TriGrid, bin_of, closest, closest_of_items, contains_binned, dist2_to_triangle
from .patches import PatchedMesh

#: largest step of one iteration, in dx (and at most half the distance to the wall)
STEP_CAP = 0.05
#: largest displacement from the lattice point, in dx (keeps wall particles in the shell)
DISP_CAP = 0.75
#: a wall thinner than this (dx) has its layers on both faces within one kernel support
THIN_WALL = 2.5
#: a particle that changes sides lands this far (dx) from the mirror point, along the face
LAND_SHIFT = 0.35
#: a lattice cube (half-diagonal sqrt(3)/2 dx) reaches into the slab within dx of the
#: surface from this distance (dx)
SLAB_REACH = 1.0 + 0.5 * math.sqrt(3.0)


#: fast-math of the packing sums: reassociation lets LLVM vectorise the per-row
#: reductions over a run of cells (each row is summed by one thread in a fixed order,
#: so the result is still deterministic)
SUM_FASTMATH = {"reassoc", "contract", "arcp", "nsz"}


@functools.lru_cache(maxsize=None)
def _sums_for(name: str, with_sum: bool, weighted: bool = False):
    """Compiled gradient sum_j V grad_i W_ij of the particles ``rows`` (and the kernel
    sum Gamma_i = sum_j V W_ij, self included, where ``with_sum``: the metrics; the
    iterations need the gradient alone), walking the cell list (SortedCells): no
    neighbour list is stored. ``weighted``: each pair's term times 1 + kappa (e_i + e_j),
    e of the rows in ``erow`` and of the slots in ``es`` (the pressure term of ``pack``'s
    ``kappa``)."""
    KID = get_kernel(name).id  # by number: a closure holding a dispatcher is never cached
    SUM = with_sum
    WEIGHTED = weighted

    @nb.njit(cache=True, parallel=True, fastmath=SUM_FASTMATH)
    def sums(xs, start, coord, u, cs, ncell, reach, radius, x, rows, h, norm, vol, gam, grad, kappa, erow, es):
        r2max = radius * radius
        tiny = 1e-12 * h
        nrun = (2 * reach + 1) ** 2
        for c in nb.prange(n_row_chunks(rows.size)):
            runs = np.empty((nrun, 2), np.int64)
            a0, a1 = row_chunk(c, rows.size)
            for a in range(a0, a1):
                i = rows[a]
                n = stencil_runs(coord[i], u[i], cs, ncell, start, r2max, reach, runs)
                xi0, xi1, xi2 = x[i, 0], x[i, 1], x[i, 2]
                g = 0.0
                gx = 0.0
                gy = 0.0
                gz = 0.0
                for k in range(n):
                    t0, t1 = runs[k, 0], runs[k, 1]
                    # rounded up to whole vector steps, the slots past the run masked
                    # (SortedCells.xs is padded): 9-15 % off the sums on one core
                    for t in range(t0, t0 + (t1 - t0 + LANES - 1) // LANES * LANES):
                        d0 = xi0 - xs[0, t]
                        d1 = xi1 - xs[1, t]
                        d2 = xi2 - xs[2, t]
                        r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                        # branch-free: the kernel is 0 beyond its support, dW(0) = 0
                        m = 1.0 if t < t1 else 0.0
                        f = m * kernel_dw(KID, r, h, norm) / max(r, tiny)
                        if WEIGHTED:
                            f *= 1.0 + kappa * (erow[a] + es[t])
                        gx += f * d0
                        gy += f * d1
                        gz += f * d2
                        if SUM:
                            g += m * kernel_w(KID, r, h, norm)
                gam[a] = vol * g
                grad[a, 0] = vol * gx
                grad[a, 1] = vol * gy
                grad[a, 2] = vol * gz
    return sums


def _gradient_sums(kernel, x, rows, h, dx, with_sum=False, cells=None, out=None, pressure=None):
    """(Gamma, sum_j V grad W) of the particles ``rows`` among all of ``x``, V = dx^3.
    ``cells``: the cell list of ``x`` (SortedCells), else built; ``out``: the arrays
    (Gamma, grad) to fill; ``pressure``: (kappa, e) with e of every particle of ``x``, for
    sum_j V (1 + kappa (e_i + e_j)) grad W."""
    cells = SortedCells.build(x, kernel.support * h) if cells is None else cells
    rows = np.ascontiguousarray(rows, np.int64)
    gam, grad = (np.empty(len(rows)), np.empty((len(rows), 3))) if out is None else out
    g = cells.grid
    if pressure is None:
        kappa, erow, es = 0.0, np.empty(0), np.empty(0)
    else:
        kappa, e = pressure
        erow = e[rows]
        es = np.zeros(cells.xs.shape[1])       # the padded slots (masked) read 0
        es[:len(x)] = e[cells.order]
    _sums_for(kernel.name, with_sum, pressure is not None)(
        cells.xs, cells.start, cells.coord, cells.u, g.cell_size, g.ncell, cells.reach, cells.radius, x, rows, h,
        kernel.norm(3, h), dx**3, gam, grad, kappa, erow, es)
    return gam, grad


def lattice_kernel_sum(kernel, h: float, dx: float) -> float:
    """dx^3 sum_j W on a perfect cubic lattice (validation-data.md 0.1: 0.999980 at h = dx)."""
    n = int(math.ceil(kernel.support * h / dx)) + 1
    g = np.arange(-n, n + 1) * dx
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    r = np.sqrt(X**2 + Y**2 + Z**2).ravel()
    norm = kernel.norm(3, h)
    return float(dx**3 * sum(kernel.w(float(ri), h, norm) for ri in r))


@nb.njit(cache=True)
def _candidates(tri, lo, cell, nb3, start, items, pts, cutoff, count_only, cnt, out):
    """Per point, the triangles of its bin closer than ``cutoff`` (CSR: counts, items)."""
    n = 0
    for q in range(pts.shape[0]):
        p = pts[q]
        cid = bin_of(p, lo, cell, nb3)
        m = 0
        if cid >= 0:
            for s in range(start[cid], start[cid + 1]):
                t = items[s]
                if dist2_to_triangle(p, tri, t) < cutoff * cutoff:
                    if not count_only:
                        out[n] = t
                    n += 1
                    m += 1
        cnt[q] = m
    return n


@nb.njit(cache=True, parallel=True)
def _closest_listed(tri, ball, start, items, rows, pts, dmax, out_d, out_t, out_c):
    """:func:`pipeline.geometry.inside.closest` of point q over candidate row rows[q]."""
    for q in nb.prange(pts.shape[0]):
        out_c[q] = 0.0
        out_d[q], out_t[q] = closest_of_items(tri, ball, items, start[rows[q]], start[rows[q] + 1], pts[q],
                                              dmax, -1, out_c[q])


class _NearFaces:
    """The wall faces within ``cutoff`` of each moving particle's lattice point: a
    point within ``cutoff - dmax`` of that lattice point gets its exact distance (up
    to ``dmax``) from this short list instead of a bin of the whole surface."""

    def __init__(self, tri: np.ndarray, x0: np.ndarray, cutoff: float, cell: float):
        grid = TriGrid(tri, cell=cell, reach=cutoff)
        x0 = np.ascontiguousarray(x0, np.float64)
        cnt = np.empty(len(x0), np.int64)
        args = (grid.tri, grid.lo, grid.cell, grid.n, grid.start, grid.items, x0, cutoff)
        n = _candidates(*args, True, cnt, np.empty(0, np.int64))
        self.items = np.empty(n, np.int64)
        _candidates(*args, False, cnt, self.items)
        self.start = np.concatenate([[0], np.cumsum(cnt)])
        self.tri, self.ball = grid.tri, grid.ball

    def closest(self, rows, pts, dmax):
        """Distance (capped at dmax), triangle (-1 beyond) and closest point of the
        points ``pts``, point q searched in the list of moving particle rows[q]."""
        pts = np.ascontiguousarray(pts, np.float64)
        d = np.empty(len(pts))
        t = np.empty(len(pts), np.int64)
        c = np.empty((len(pts), 3))
        _closest_listed(self.tri, self.ball, self.start, self.items, np.ascontiguousarray(rows, np.int64), pts, dmax, d, t, c)
        return d, t, c


@dataclass
class PackReport:
    before: dict
    after: dict
    n_moving: int
    n_support: int
    iterations: int
    converged: bool
    criterion: str = ""
    residual_history: list = field(default_factory=list)
    wall_s: float = 0.0
    #: wall time of the set-up (support, container, face lists), of the iterations and
    #: of the two quality evaluations (s): they scale differently with dx
    times_s: dict = field(default_factory=dict)
    #: the dithered sides of the surface layer: particles moved across the wall
    #: surface each way, the fluid count minus the fluid volume / dx^3 of the layer
    #: before and after
    sides: dict = field(default_factory=dict)
    #: surface-layer particles (both sides) at walls thinner than THIN_WALL dx, released
    #: with ``pull_thin`` and ``floor_thin``
    n_thin_wall_layer: int = 0


class _Problem:
    """The packing sub-problem: support particles near the walls, which of them move,
    which form the surface layer, and the wall-surface queries."""

    def __init__(self, ps: ParticleSet, fluid: PatchedMesh, dx, h, R, band, kernel, dither=True, members=True,
                 seed=0):
        self.dx, self.h, self.R = dx, h, R
        # largest displacement of a mover from its lattice point, in dx: DISP_CAP, and
        # with the dithered sides a jump across the surface before it (< 0.87 dx to the
        # face, dx/2 beyond, LAND_SHIFT dx along it; a member from beyond dx jumps less:
        # < SLAB_REACH - 1/2 dx to its offset, LAND_SHIFT along it)
        disp = DISP_CAP + (0.87 + 0.5 + LAND_SHIFT + 0.03 if dither else 0.0)
        self.kernel = kernel
        self.walls = fluid.submesh(fluid.wall_groups())
        self.wall_normals = self.walls.face_normals()
        radius = kernel.support * h
        # the exact wall distance only where it decides who moves and the metric groups
        cut = max(band, R) + dx
        grid = TriGrid(self.walls.triangles, cell=dx, reach=cut)
        d, t, c = closest(grid, ps.x, cut)
        d[t < 0] = np.inf
        # the closest point only where the dithering needs it: the lattice cubes that reach
        # into the slab within dx of the surface
        near = np.flatnonzero(d < (SLAB_REACH if members else 1.0) * dx)
        c = c[near]
        # the bounding step only needs faces within 2 dx (steps are <= STEP_CAP dx)
        self.near = 2.0 * dx
        # distance to the permeable patches: the movers beside them stay on their side of
        # the patch (``pn``, ``pb`` below), so the markers and buffers behind it keep
        # their lattice, and the dithered jumps land clear of them
        perm = fluid.submesh(fluid.permeable_groups())
        d_perm = np.full(ps.n, np.inf, np.float32)     # (71 M particles at the paper's dx)
        behind = np.zeros(ps.n, bool)
        pg = None
        if len(perm.faces):
            pg = TriGrid(perm.triangles, cell=max((R + 2 * dx) / 3, dx), reach=R + 2 * dx)
            dp, tp, cp = closest(pg, ps.x, R + 2 * dx)
            k = np.flatnonzero(tp >= 0)
            d_perm[k] = dp[k]
            behind[k] = np.einsum("ij,ij->i", ps.x[k] - cp[k], perm.face_normals()[tp[k]]) > 0
            del dp, tp, cp, k
        fl_all, wl_all = ps.kind == Kind.FLUID, ps.kind == Kind.WALL
        # the wall beside the buffers (beyond a patch's plane) is frozen with them: the
        # shell there is not R thick around it (the wall faces end at the patch)
        movable = (fl_all & (d < band)) | (wl_all & (d < R - dx) & ~behind)
        lay = movable[near]
        jump, land, flip, self.sides = np.empty(0, np.int64), np.empty((0, 3)), np.empty(0, bool), {}
        member = np.zeros(ps.n, bool)
        member[near[lay]] = d[near[lay]] < dx
        if dither:
            jump, land, flip, self.sides, member[near[lay]] = self._dither(ps, grid, pg, cut, near[lay], t[near[lay]],
                                                                             c[lay], members, seed)
        del grid, c
        on = np.flatnonzero(ps.kind != Kind.MARKER)
        lat = _LatticeIndex(ps.x[on], dx)
        # support: the particles within reach of a mover's lattice point (a mover moves
        # < disp + 0.25 dx): its neighbours (``n_iter`` rows: all the iterations sort and
        # sum over), and the complete supports of the frozen particles whose kernel sum
        # a mover can change (the metrics' rows), with the frozen container beyond the
        # shell (added for the packing only); movers first, rows in that order
        pad = int(math.ceil(radius / dx))
        field = lat.distance_field(ps.x[movable], pad)
        dmov = lat.sample(field, ps.x[on], pad)
        keep = dmov <= 2 * radius + (disp + 1.25) * dx
        sup, dmov = on[keep], dmov[keep]
        box = _container(lat, ps.x[sup[wl_all[sup]]], radius)
        dbox = lat.sample(field, box, pad)
        del field
        reach = radius + (disp + 0.25) * dx
        rank = np.concatenate([np.where(movable[sup], 0, np.where(dmov <= reach, 1, 2)),
                               np.where(dbox <= reach, 1, 2)])
        xr = np.concatenate([ps.x[sup], box])
        # within a rank, by block of the lattice: the gradient sums walk the rows in this
        # order and neighbouring rows then share cells in cache (a random order: 6x slower)
        order = np.lexsort((lat.blocks(xr, pad), rank))
        #: each row's particle in ``ps`` (-1: a container point)
        self.src = np.concatenate([sup, np.full(len(box), -1)])[order]
        real = self.src >= 0
        self.n_iter = int((rank <= 1).sum())
        self.affected = np.arange(len(order)) < self.n_iter
        # the metrics' rows: within reach of a mover without the dithering (the same
        # frozen ring with or without it)
        self.ring = np.concatenate([dmov <= radius + dx, np.zeros(len(box), bool)])[order]
        s = np.maximum(self.src, 0)
        self.x0 = xr[order]
        del xr
        k = np.where(real, ps.kind[s], -1)
        ds = np.where(real, d[s], np.inf)
        self.d0 = ds
        fl, wl = k == Kind.FLUID, k == Kind.WALL
        self.fluid_mask, self.wall_mask = fl, wl
        self.side = np.where(fl, -1.0, 1.0)      # along the face normal (out of the fluid)
        # beside a permeable patch (within R + 2 dx): the metrics' own group, since the
        # buffers there keep the lattice (the inflow copies them upstream)
        self.near_perm = real & (d_perm[s] < R + 2 * dx)
        self.behind = real & behind[s]
        self.movable = real & movable[s]
        self.layer = self.movable & member[s]
        del member
        self.thin = np.zeros(len(ds), bool)
        self._dchk = self._xchk = None      # last exact wall distance of each mover, and where
        n_mov = int(self.movable.sum())
        self.fixed, self.ray = np.zeros(n_mov, bool), np.zeros((n_mov, 3))   # last projection
        # the dithered jumps by row; each mover's reference point (the displacement cap):
        # its lattice point, or where it jumps to
        row = np.full(ps.n, -1)
        row[self.src[real]] = np.flatnonzero(real)
        self.jump_rows, self.jump_to, self.jump_flips = row[jump], land, flip
        del row
        self.switched = np.zeros(n_mov, bool)
        self.jumped = np.zeros(n_mov, bool)
        self.ref = self.x0[:n_mov].copy()
        self.ref[self.jump_rows] = land
        # the movers within R + 2 dx of a permeable patch keep at least half their
        # reference point's distance from the patch's plane, on their side of it:
        # pn . x >= pb (pn = 0 elsewhere), so they slide along the patch but never reach it
        self.pn, self.pb = np.zeros((n_mov, 3)), np.zeros(n_mov)
        if pg is not None:
            dp, tp, cp = closest(pg, self.ref, R + 2 * dx)
            k = np.flatnonzero(tp >= 0)
            nrm = perm.face_normals()[tp[k]]
            s0 = np.einsum("ij,ij->i", self.ref[k] - cp[k], nrm)
            self.pn[k] = np.sign(s0)[:, None] * nrm
            self.pb[k] = np.einsum("ij,ij->i", self.pn[k], cp[k]) + 0.5 * np.abs(s0)
        del pg
        # ``bound`` asks for distances up to 2 dx at points within DISP_CAP dx of the
        # reference point, and up to dx/2 at points within DISP_CAP dx + 1.1 dx of it
        # (the lattice points of the jumping particles, for the metrics before, are
        # within SLAB_REACH dx of their closest face's point, which is within 0.61 dx of
        # the reference point)
        mov = np.flatnonzero(self.movable)
        self.faces = _NearFaces(self.walls.triangles, self.ref[mov], (DISP_CAP + 2.25) * dx, dx)
        self.floor, self.pull = np.ones(n_mov), np.ones(n_mov)
        self.thin_wall = self._thin_walls(n_mov)

    def _dither(self, ps: ParticleSet, grid: TriGrid, perm: TriGrid | None, cut: float, a, t, c, members, seed):
        """Members and sides of the surface layer by error diffusion (module docstring).
        ``a``: the movers whose lattice cube reaches into the slab within dx of the
        wall surface, ``t`` and ``c`` their closest wall face and point. Membership:
        the fraction w of each one's cube inside the slab, carried along the
        particles of each face in Z order (a member where the carried sum reaches
        1/2), so that the layer holds the slab's volume / dx^3 in any run of the
        order. Sides: the fraction phi of the cube on the fluid side, carried the
        same way over the same particles, the members within dx of the surface free
        to change sides and the others keeping theirs, so that the fluid count of
        any run matches its fluid volume to within one particle. A member farther
        than dx jumps to its offset dx/2, one that changes sides to the offset on
        the other side, LAND_SHIFT dx beside that point along the face (a direction
        drawn from ``seed``). A jump only to a clean offset (at dx/2 from every face:
        not in a wall thinner than dx, at a facet edge nor in a corner, and from
        every permeable patch, ``perm``: their faces, or None): a member beyond dx
        needs its own, a change of sides both; the others keep their place and
        carry their share on. At walls thinner than THIN_WALL dx, and everywhere
        with ``members`` False, the members are the particles within dx (then the
        sides only over those with both offsets clean, as before the members were
        dithered). Returns the
        particles that jump, their landing points, whether each changes sides, the
        counts and the membership of ``a``."""
        dx = self.dx

        def clear(p):
            ok = closest(grid, p, cut)[0] >= 0.5 * dx * (1.0 - 1e-3)
            if perm is not None:
                dp, tp, _ = closest(perm, p, dx)
                ok &= (tp < 0) | (dp >= 0.5 * dx * (1.0 - 1e-3))
            return ok

        nrm = self.wall_normals[t]                         # out of the fluid
        was = ps.kind[a] == Kind.FLUID
        side = np.where(was, -1.0, 1.0)[:, None]
        own, other = c + 0.5 * dx * side * nrm, c - 0.5 * dx * side * nrm
        x = ps.x[a]
        ok_own, ok_other = clear(own), clear(other)
        # at a wall thinner than THIN_WALL dx a cube beyond one face's slab lies in the
        # other's: there the members are the particles within dx, as the thin walls'
        # free layers expect (_thin_walls)
        thick = np.zeros(len(a), bool)
        if members:
            q = c + 0.5 * THIN_WALL * dx * nrm
            thick = closest(grid, q, cut)[0] >= 0.5 * THIN_WALL * dx * (1.0 - 1e-7)
        n = np.ascontiguousarray(nrm)
        s = np.einsum("ij,ij->i", x - c, nrm) / dx         # from the face's plane, + out of the fluid
        phi = _fluid_fraction(s, n)                         # the cube's fraction on the fluid side
        key = np.round((x - x.min(0)) / dx).astype(np.int64)
        order = np.lexsort((_morton(key), t))
        # (a lattice plane at dx from a face parallel to it, within round-off, jumps
        # beside its offset point: projected, it would land on the next plane's point)
        inner = np.linalg.norm(x - c, axis=1) < dx * (1.0 - 1e-6 if members else 1.0)
        # members: at thick walls by error diffusion of w, the cube's fraction in the slab
        # |sigma| < dx (sigma the signed distance, + out of the fluid), so that the layer
        # holds the slab's volume / dx^3 in any run of the order (a particle beyond dx
        # whose offset point is not clean stays out, its share carried on); at thin ones
        # the particles within dx
        mem = inner.copy()
        th = order[thick[order]]
        w = _fluid_fraction(s[th] - 1.0, n[th]) - _fluid_fraction(s[th] + 1.0, n[th])
        mem[th] = _error_diffusion(w, np.where(inner[th] | ok_own[th], -1, 0).astype(np.int8))
        # sides by error diffusion of phi over the particles with both offsets clean (a
        # cube at a thin wall or in a corner has other faces than its closest one, and
        # its phi is not its fluid fraction): free for the members within dx that the
        # surface cuts (they jump < 0.87 + 0.5 + LAND_SHIFT dx), kept by the others, their
        # share carried on; with the members by distance all those within dx are free
        clean = ok_own & ok_other
        free = mem & inner & (((phi > 0.0) & (phi < 1.0)) | (not members))
        rows = order[clean[order]]
        fluid = was.copy()
        fluid[rows] = _error_diffusion(phi[rows], np.where(free, -1, was).astype(np.int8)[rows])
        flip = fluid != was
        go = flip | (mem & ~inner)
        land = np.where(flip[:, None], other, own)[go]
        # land beside the offset point, not on it: on a facet parallel to a lattice plane
        # the mirror of a lattice point is another one's offset point (measured: pairs
        # at distance 0, where the kernel gradient vanishes and they never part)
        base, n_f = land.copy(), nrm[go]
        v = np.random.default_rng(seed).normal(size=land.shape)
        v -= np.einsum("ij,ij->i", v, n_f)[:, None] * n_f
        v *= (LAND_SHIFT * dx) / np.maximum(np.linalg.norm(v, axis=1), 1e-300)[:, None]
        for sign in (1.0, -1.0):
            todo = np.flatnonzero(np.all(land == base, axis=1))
            q = land[todo] + sign * v[todo]
            ok = clear(q)
            land[todo[ok]] = q[ok]
        return a[go], land, flip[go], {
            "layer_particles": int(mem.sum()), "slab_candidates": len(a),
            "members_beyond_dx": int((mem & ~inner).sum()), "within_dx_not_members": int((inner & ~mem).sum()),
            "fluid_to_wall": int((flip & was).sum()), "wall_to_fluid": int((flip & ~was).sum()),
            "fluid_count_minus_volume_lattice": float(was[rows].sum() - phi[rows].sum()),
            "fluid_count_minus_volume_dithered": float(fluid[rows].sum() - phi[rows].sum())}, mem

    def apply_dither(self, x):
        """Move the dithered particles to their offset point (positions ``x``), those
        that change sides to their new side (masks)."""
        x[self.jump_rows] = self.jump_to
        self.d0[self.jump_rows] = 0.5 * self.dx
        self.jumped[self.jump_rows] = True
        j = self.jump_rows[self.jump_flips]
        self.switched[j] = True
        for m in (self.fluid_mask, self.wall_mask):
            m[j] ^= True
        self.side[j] *= -1.0

    def _thin_walls(self, n_mov):
        """The layer movers (either side) at a wall thinner than THIN_WALL dx: the medial
        test of :func:`_bound_movers` at THIN_WALL dx / 2 into the wall from the closest
        surface point, along the face normal."""
        out = np.zeros(n_mov, bool)
        rows = np.flatnonzero(self.layer[:n_mov])
        if not len(rows):
            return out
        _, t, c = self.faces.closest(rows, self.ref[rows], 2.0 * self.dx)
        ok = t >= 0
        u = self.wall_normals[np.maximum(t, 0)]
        s = 0.5 * THIN_WALL * self.dx
        dq = self.faces.closest(rows, c + s * u, s)[0]
        out[rows] = ok & (dq < s * (1.0 - 1e-7))
        return out

    def bound(self, x, mov, x0):
        """Surface bounding of the moving particles ``mov`` (the first len(mov) of the
        support): the displacement from the lattice point ``x0`` is capped at DISP_CAP dx,
        the layer is put at offset dx/2 and the others at >= dx/2 (released: the layer
        on its spring, everything at >= floor dx/2), both limited to the medial surface
        (see the module docstring), and the movers beside a permeable
        patch are kept on their side of it (:func:`_off_patch`). Returns a lower bound of the
        distance to the wall surface of every moving particle (capped at 2 dx): exact
        for the layer and wherever it was recomputed; elsewhere the last exact distance
        minus the distance moved since, so that particles far from the wall are not
        queried every iteration. Sets ``fixed`` (the movers put on their offset) and
        ``ray`` (there, their unit direction from the closest surface point)."""
        n = len(mov)
        if self._xchk is None:            # no distance known yet (-inf): every mover is queried
            self._dchk, self._xchk = np.full(n, -np.inf), x[:n].copy()
        d = np.empty(n)
        f = self.faces
        _bound_movers(x, x0, self.pn, self.pb, self.dx, self.near, self.pull, self.floor, self.layer, self.side, self.wall_normals,
                      f.tri, f.ball, f.start, f.items, self._dchk, self._xchk, self.thin, d, self.fixed, self.ray)
        return d


@nb.njit(cache=True, inline="always")
def _near_face(tri, ball, start, items, a, p, dmax, c):
    """Distance (capped at dmax) and triangle of the closest of mover a's faces to p;
    the closest point into ``c``."""
    c[:] = 0.0
    return closest_of_items(tri, ball, items, start[a], start[a + 1], p, dmax, -1, c)


@nb.njit(cache=True, parallel=True)
def _bound_movers(x, x0, pn, pb, dx, near, pull, floor, layer, side, normals, tri, ball, start, items, dchk, xchk, thin,
                  d, fixed, ray):
    """:meth:`_Problem.bound` of every mover a (rows 0..len(d)-1 of x): capped, queried
    where it may be within 0.6 dx or is in the layer, and projected (medial offset
    by bisection and the wedge walk of :func:`_wedge`)."""
    n = d.shape[0]
    for ch in nb.prange(n_row_chunks(n)):
        c = np.empty(3)
        w = np.empty(3)
        u = np.empty(3)
        q = np.empty(3)
        a0, a1 = row_chunk(ch, n)
        for a in range(a0, a1):
            fixed[a] = False
            m2 = 0.0
            for k in range(3):
                m2 += (x[a, k] - x0[a, k]) ** 2
            m = math.sqrt(m2)
            if m > DISP_CAP * dx:
                for k in range(3):
                    x[a, k] = x0[a, k] + (x[a, k] - x0[a, k]) * (DISP_CAP * dx / m)
            moved = 0.0
            for k in range(3):
                moved += (x[a, k] - xchk[a, k]) ** 2
            dlow = dchk[a] - math.sqrt(moved)
            if not (layer[a] or dlow < 0.6 * dx):
                d[a] = dlow
                continue
            p = x[a]
            # searched below an upper bound (the last exact distance plus the distance
            # moved): the same result as from ``near``, with fewer faces to test
            known = 0.0 <= dchk[a] < near
            cap = min(near, (dchk[a] + math.sqrt(moved)) * (1.0 + 1e-9) + 1e-12 * dx) if known else near
            dr, t = _near_face(tri, ball, start, items, a, p, cap, c)
            if t < 0:
                dr = near
            d[a] = dr
            dchk[a] = dr
            xchk[a] = p
            lowest = 0.5 * dx * (floor[a] if pull[a] < 1.0 else 1.0)
            if t < 0 or not (layer[a] or dr < lowest):
                continue
            if pull[a] < 1.0 and lowest <= dr < 0.5 * dx:
                continue             # released: free between the floor and the offset
            if dr < 1e-9 * dx:           # on the surface (round-off): the face normal, own side
                for k in range(3):
                    u[k] = normals[t, k] * side[a]
            else:
                for k in range(3):
                    u[k] = (p[k] - c[k]) / dr
            s = lowest if dr < lowest else 0.5 * dx
            for k in range(3):
                q[k] = c[k] + s * u[k]
            # (the medial tests only ask whether a face is nearer than s: searched below s)
            medial = _near_face(tri, ball, start, items, a, q, s, w)[0] < s * (1.0 - 1e-7)
            if medial:                   # bisection for the medial offset on [current distance, dx/2]
                lo, hi = min(dr, s), s
                for _ in range(4):       # to (dx/2) / 16; lo is always a valid point
                    mid = 0.5 * (lo + hi)
                    for k in range(3):
                        q[k] = c[k] + mid * u[k]
                    if _near_face(tri, ball, start, items, a, q, mid, w)[0] >= mid * (1.0 - 1e-7):
                        lo = mid
                    else:
                        hi = mid
                s, medial = _wedge(tri, ball, start, items, a, near, dx, c, u, lo, hi, q, w)
            elif pull[a] < 1.0 and dr > s and layer[a]:
                # released layer: pulled the fraction ``pull`` of the way back to its offset
                # (a spring; pinned is pull = 1), pushed all the way where nearer than it
                s = dr + pull[a] * (s - dr)
                for k in range(3):
                    q[k] = c[k] + s * u[k]
            thin[a] = medial
            fixed[a] = True
            for k in range(3):
                ray[a, k] = u[k]
                x[a, k] = q[k]
                xchk[a, k] = q[k]
            d[a] = s
            dchk[a] = s
        for a in range(a0, a1):
            _off_patch(x, x0, pn, pb, dx, a, d)


@nb.njit(cache=True, inline="always")
def _off_patch(x, x0, pn, pb, dx, a, d):
    """Mover a beside a permeable patch back onto its side, pn[a] . x >= pb[a] (a
    half-space that holds x0), then its displacement capped at DISP_CAP dx again, along
    the line to x0 (which stays in the half-space); ``d`` (a lower bound of the wall
    distance) less the distance moved."""
    t = pb[a]
    for k in range(3):
        t -= pn[a, k] * x[a, k]
    if t <= 0.0:
        return
    m2 = 0.0
    for k in range(3):
        y = x[a, k] + t * pn[a, k]
        m2 += (y - x0[a, k]) ** 2
    f = min(1.0, DISP_CAP * dx / max(math.sqrt(m2), 1e-300))
    moved = 0.0
    for k in range(3):
        y = x0[a, k] + (x[a, k] + t * pn[a, k] - x0[a, k]) * f
        moved += (y - x[a, k]) ** 2
        x[a, k] = y
    d[a] -= math.sqrt(moved)


@nb.njit(cache=True, inline="always")
def _wedge(tri, ball, start, items, a, near, dx, c, u, lo, hi, q, w):
    """From the medial point c + lo u, move along the bisector of the two nearest
    faces towards the offset dx/2 where they form a wedge (normals < 120 deg apart:
    a concave corner, not a wall thinner than dx). Each sub-step is shorter than
    the current distance to the surface, so no face is crossed. Writes the point
    into q; returns (its distance, capped at dx/2; whether it is short of dx/2)."""
    for k in range(3):
        q[k] = c[k] + hi * u[k]
    _near_face(tri, ball, start, items, a, q, near, w)
    bn = 0.0
    for k in range(3):
        w[k] = q[k] - w[k]               # towards the second face's closest point, reversed
        bn += w[k] * w[k]
    bn = max(math.sqrt(bn), 1e-300)
    b2 = 0.0
    for k in range(3):
        w[k] = u[k] + w[k] / bn          # bisector u + ub
        b2 += w[k] * w[k]
    cos = 0.5 * math.sqrt(b2)
    for k in range(3):
        q[k] = c[k] + lo * u[k]
    dist = lo
    if cos > 0.5:
        for k in range(3):
            w[k] /= 2.0 * cos
        rem = (0.5 * dx - lo) / cos
        scratch = np.empty(3)
        for _ in range(3):
            if rem <= 1e-6 * dx:
                break
            step = min(rem, 0.9 * dist)
            for k in range(3):
                q[k] += step * w[k]
            rem -= step
            dist = _near_face(tri, ball, start, items, a, q, near, scratch)[0]
    return min(dist, 0.5 * dx), dist < 0.5 * dx * (1.0 - 1e-3)


@nb.njit(cache=True, parallel=True)
def _advance(x, u, grad, d, momentum, step, cap, old):
    """One heavy-ball step of the movers (rows 0..len(u)-1 of x; module docstring):
    u <- momentum u - step grad, capped at ``cap`` and half the distance to the wall
    ``d`` (so that no face is crossed), x <- x + u; the positions before it into
    ``old``. Returns sum |grad|^2 (the residual)."""
    n = u.shape[0]
    part = np.zeros(n_row_chunks(n))
    for c in nb.prange(n_row_chunks(n)):
        a0, a1 = row_chunk(c, n)
        acc = 0.0
        for a in range(a0, a1):
            m2 = 0.0
            for k in range(3):
                u[a, k] = momentum * u[a, k] - step * grad[a, k]
                m2 += u[a, k] * u[a, k]
                acc += grad[a, k] * grad[a, k]
            lim = min(cap, 0.5 * d[a])
            f = min(1.0, lim / max(math.sqrt(m2), 1e-300))
            for k in range(3):
                u[a, k] *= f
                old[a, k] = x[a, k]
                x[a, k] += u[a, k]
        part[c] = acc
    return part.sum()


@nb.njit(cache=True, parallel=True)
def _settle(x, old, u, fixed, ray):
    """After the surface bounding: the projection removes the velocity along the
    surface normal of the movers it put on their offset (its own jump is not carried
    into the next step: with the momentum that would feed limit cycles). Returns the
    sum of the squared steps and the largest step of the iteration."""
    n = u.shape[0]
    nc = n_row_chunks(n)
    s2 = np.zeros(nc)
    smax = np.zeros(nc)
    for c in nb.prange(nc):
        a0, a1 = row_chunk(c, n)
        acc = 0.0
        top = 0.0
        for a in range(a0, a1):
            if fixed[a]:
                un = u[a, 0] * ray[a, 0] + u[a, 1] * ray[a, 1] + u[a, 2] * ray[a, 2]
                for k in range(3):
                    u[a, k] -= un * ray[a, k]
            m2 = 0.0
            for k in range(3):
                m2 += (x[a, k] - old[a, k]) ** 2
            acc += m2
            top = max(top, m2)
        s2[c] = acc
        smax[c] = top
    return s2.sum(), math.sqrt(smax.max()) if nc else 0.0


@nb.njit(cache=True, parallel=True)
def _fluid_fraction(s, nrm):
    """Volume fraction of the unit cube centred on each point on the side p.n < -s
    of a plane (n unit, s the centre's signed distance in cube edges): with n sorted
    |n1| <= |n2| <= |n3|, the fraction along p3 is clamp(alpha - beta p1, 0, 1),
    integrated over p1 exactly (C: antiderivative of the clamp) and over p2 by the
    midpoint rule (64 rows)."""
    m = 64
    out = np.empty(s.size)
    for i in nb.prange(s.size):
        c = np.sort(np.abs(nrm[i]))
        beta = c[0] / c[2]
        f = 0.0
        for k in range(m):
            p2 = -0.5 + (k + 0.5) / m
            alpha = (-s[i] - c[1] * p2) / c[2] + 0.5
            if beta < 1e-9:
                f += min(max(alpha, 0.0), 1.0)
            else:
                f += (_clamp_integral(alpha + 0.5 * beta) - _clamp_integral(alpha - 0.5 * beta)) / beta
        out[i] = f / m
    return out


@nb.njit(cache=True, inline="always")
def _clamp_integral(y):
    """Antiderivative of clamp(y, 0, 1), zero at y <= 0."""
    if y <= 0.0:
        return 0.0
    if y < 1.0:
        return 0.5 * y * y
    return y - 0.5


def _morton(key: np.ndarray) -> np.ndarray:
    """Z-order (Morton) index of non-negative integer 3-vectors (21 bits per axis):
    any ball is covered by a few runs of it, unlike a raster order (one per row)."""
    out = np.zeros(len(key), np.int64)
    for b in range(21):
        for k in range(3):
            out |= ((key[:, k] >> b) & 1) << (3 * b + k)
    return out


@nb.njit(cache=True)
def _error_diffusion(phi, keep):
    """1-bit error diffusion of the fractions phi in their order: True where the carried
    sum reaches 1/2, or ``keep`` where that is 0 or 1 (-1: free); the error of a kept
    value is carried on like any other."""
    out = np.empty(phi.size, np.bool_)
    acc = 0.0
    for i in range(phi.size):
        acc += phi[i]
        out[i] = acc >= 0.5 if keep[i] < 0 else keep[i] == 1
        if out[i]:
            acc -= 1.0
    return out


class _LatticeIndex:
    """Integer keys of the lattice the particles were built on (lattice.py): the
    frozen particles sit on it exactly, and the packing asks which lattice points
    near the walls hold no particle and how far each one is from the movers."""

    def __init__(self, x: np.ndarray, dx: float):
        self.dx = dx
        self.origin = x[0] - dx * np.round(x[0] / dx)
        k = np.round((x - self.origin) / dx)
        off = np.abs(x - self.origin - k * dx).max() if len(x) else 0.0
        if off > 1e-3 * dx:
            raise ValueError(f"pack: the particles are not on a lattice of spacing dx = {dx:g} m "
                             f"(offset {off / dx:.2g} dx): pack the file written by `airblast lattice`, "
                             "with the scene's dx")
        self.keys = k.astype(np.int64)
        self.lo = self.keys.min(0)
        self.shape = self.keys.max(0) - self.lo + 1

    def index(self, x: np.ndarray, pad: int = 0):
        """Grid index of points x in the lattice's box grown by ``pad`` points."""
        return np.round((x - self.origin) / self.dx).astype(np.int64) - self.lo + pad

    def blocks(self, x: np.ndarray, size: int) -> np.ndarray:
        """Linear index (z fastest) of the block of size^3 lattice points holding each
        point x of the lattice's box grown by ``size`` points."""
        b = self.index(x, size) // size
        n = self.shape // size + 3
        return (b[:, 0] * n[1] + b[:, 1]) * n[2] + b[:, 2]

    def distance_field(self, src: np.ndarray, pad: int = 0) -> np.ndarray:
        """Distance (float32) of every point of the lattice's box grown by ``pad`` points
        to the nearest of the lattice points ``src`` (exact Euclidean distance
        transform; inf without sources)."""
        shape = tuple(self.shape + 2 * pad)
        if not len(src):
            return np.full(shape, np.inf, np.float32)
        from scipy.ndimage import distance_transform_edt
        free = np.ones(shape, bool)
        free[tuple(self.index(src, pad).T)] = False
        return distance_transform_edt(free, sampling=self.dx).astype(np.float32)

    def sample(self, field: np.ndarray, at: np.ndarray, pad: int = 0) -> np.ndarray:
        """``field`` (of :meth:`distance_field`) at the lattice points ``at``."""
        return field[tuple(self.index(at, pad).T)].astype(np.float64)


def _container(lat: _LatticeIndex, wall: np.ndarray, radius: float) -> np.ndarray:
    """The frozen container (Negi & Ramachandran 2021): the lattice points within
    ``radius`` of the wall particles ``wall`` that hold no particle, i.e. those
    beyond the shell's outer surface (and behind the buffers). Without them the
    shell's outer face, R = 3h from the wall, is a free surface inside the kernel
    support of the wall particles beyond the first layer: their kernel-sum deficit
    (measured on the pipe: -0.2 % at 1 dx, -0.5 % at 1.5 dx, -6 % at 2 dx) pulls the
    packed layers outwards. Packing only: they are not written out."""
    if not len(wall):
        return np.empty((0, 3))
    n = int(math.ceil(radius / lat.dx))
    taken = np.zeros(tuple(lat.shape + 2 * n), bool)
    taken[tuple(lat.index(wall, n).T)] = True
    from scipy.ndimage import binary_dilation
    g = np.arange(-n, n + 1)
    ball = (g[:, None, None] ** 2 + g[None, :, None] ** 2 + g[None, None, :] ** 2) * lat.dx**2 <= radius**2
    near = binary_dilation(taken, ball)
    near[tuple((lat.keys - lat.lo + n).T)] = False
    return lat.origin + (np.argwhere(near) + lat.lo - n) * lat.dx


def _support_of(prob: _Problem, x, row: int, n_mov: int) -> dict:
    """What lies in the kernel support of particle ``row``: neighbours, movers, jumped
    particles, the movers' largest displacement from their lattice points (those that did
    not jump) and the nearest neighbour's distance, in dx."""
    r = np.linalg.norm(x - x[row], axis=1)
    nb = np.flatnonzero((r < prob.kernel.support * prob.h) & (np.arange(len(x)) != row))
    m = nb[nb < n_mov]
    jumped = prob.jumped[m]
    disp = np.linalg.norm(x[m] - prob.x0[m], axis=1)[~jumped] / prob.dx
    return {"neighbours": int(len(nb)), "movers": int(len(m)), "jumped": int(jumped.sum()),
            "mover_disp_max_dx": float(disp.max()) if disp.size else 0.0,
            "nearest_dx": float(r[nb].min() / prob.dx) if nb.size else float("inf"),
            "self_moved_dx": float(np.linalg.norm(x[row] - prob.x0[row]) / prob.dx)}


def _metrics(prob: _Problem, x, gamma0, fluid_tri, shell_tri, mov) -> dict:
    """Quality figures (module docstring) at positions ``x``."""
    dx, h, R = prob.dx, prob.h, prob.R
    d = prob.d0.copy()                      # frozen particles have not moved
    dm = prob.faces.closest(np.arange(len(mov)), x[mov], prob.near)[0]
    # movers farther than 2 dx from the wall: the lattice distance (they moved < dx)
    d[mov] = np.where(dm < prob.near, dm, d[mov])
    # evaluate where a mover can have changed the kernel sum (the support is complete there)
    ring = prob.ring.copy()
    jumped = np.flatnonzero(prob.jumped)
    out_ring = np.flatnonzero(prob.affected & ~ring & (prob.src >= 0))
    if len(jumped) and len(out_ring):
        # and the frozen particles beyond the ring that a jumped particle reached
        from scipy.spatial import cKDTree
        reach = cKDTree(x[jumped]).query(x[out_ring], distance_upper_bound=prob.kernel.support * h)[0]
        ring[out_ring[np.isfinite(reach)]] = True
    idx = np.flatnonzero(ring & (prob.fluid_mask | (prob.wall_mask & (d < dx))))
    gam, grad = _gradient_sums(prob.kernel, x, idx, h, dx, with_sum=True)
    dev = gam / gamma0 - 1.0
    res = h * np.linalg.norm(grad, axis=1)
    di = d[idx]
    fl = prob.fluid_mask[idx]
    beside = prob.near_perm[idx]
    groups = {"interior": fl & (di > R) & ~beside, "near_wall_fluid": fl & (di <= R) & ~beside,
              "first_wall_layer": ~fl & ~beside, "near_permeable": beside}
    out = {}
    for name, sel in groups.items():
        if sel.any():
            a = np.abs(dev[sel])
            worst = np.flatnonzero(sel)[np.argmax(a)]
            out[name] = {"n": int(sel.sum()), "kernel_sum_dev_max": float(a.max()),
                         # a tail (the 99.99th percentile near the max) or a few outliers
                         "kernel_sum_dev_p9999": float(np.percentile(a, 99.99)),
                         # where the largest deviation sits: a position, its distance to the wall
                         # and what moved around it
                         "kernel_sum_dev_max_at": x[idx[worst]].tolist(), "kernel_sum_dev_max_wall_dist_dx": float(di[worst] / dx),
                         "kernel_sum_dev_max_signed": float(dev[worst]),
                         "kernel_sum_dev_max_support": _support_of(prob, x, int(idx[worst]), len(mov)),
                         "kernel_sum_dev_rms": float(np.sqrt((dev[sel] ** 2).mean())), "kernel_sum_dev_mean": float(dev[sel].mean()),
                         "residual_rms": float(np.sqrt((res[sel] ** 2).mean()))}
    # distance of the first layers to the CAD surface, relative to dx/2
    far = ~prob.near_perm
    for name, mask in (("first_wall_layer", prob.wall_mask & far), ("first_fluid_layer", prob.fluid_mask & far),
                       ("near_permeable", prob.near_perm & ~prob.behind)):
        sel = mask & (d < dx)
        if sel.any():
            e = (d[sel] - 0.5 * dx) / dx
            thick = ~prob.thin[sel]
            out.setdefault(name, {}).update({
                "n_layer": int(sel.sum()), "n_thin": int((~thick).sum()),
                "surface_dist_minus_half_dx_rms": float(np.sqrt((e**2).mean())),
                "surface_dist_minus_half_dx_rms_thick": float(np.sqrt((e[thick] ** 2).mean())) if thick.any() else 0.0,
                "surface_dist_min": float(d[sel].min() / dx)})
    # particles outside their volume (exact inside tests): fluid in the fluid, wall in the shell
    xm = x[mov]
    fl = prob.fluid_mask[mov]
    in_fluid = contains_binned(fluid_tri, xm)
    in_shell = contains_binned(shell_tri, xm[~fl])
    out["escaped"] = {"fluid": int((fl & ~in_fluid).sum()),
                      "wall": int((in_fluid[~fl] | ~in_shell).sum())}
    return out


def pack(ps: ParticleSet, fluid: PatchedMesh, shell_tri: np.ndarray, *, dx: float, h: float, R: float,
         kernel: str = "quintic", band: float | None = None, alpha: float = 0.4, momentum: float = 0.92,
         max_iter: int = 300, tol: float = 1e-3, tol_released: float = 5e-4, pull: float = 0.1, floor: float = 1.0,
         floor_thin: float = 0.5, pull_thin: float = 0.0,
         stall: float = 0.02, window: int = 20, dither: bool = True, members: bool = True, perturb: float = 0.0,
         seed: int = 0, kappa: float = 0.0,
         log=None) -> tuple[ParticleSet, PackReport]:
    """Pack the near-wall particles of ``ps`` (see the module docstring); returns a
    new ParticleSet (moved wall particles get their nearest wall patch and normal
    again) and the report. Deterministic for a given ``seed``.

    ``kappa`` > 0 (opt-in, not yet measured at the paper's dx): the force on a mover is
    -sum_j V (1 + kappa (e_i + e_j)) grad W_ij with e = Gamma / Gamma_lattice - 1 of every
    particle of its support, frozen ones included (a pressure from the kernel-sum
    deviation beside the uniform background's), so that the frozen lattice's sums next to
    the band are held too (docs/packing.md, "Scale": 2-5 lowers the pipe's maxima by up
    to half; 10 and more is too stiff for the step). Each iteration then also sums Gamma
    over the whole support."""
    t0 = time.perf_counter()
    kern = get_kernel(kernel)
    band = R + dx if band is None else band
    prob = _Problem(ps, fluid, dx, h, R, band, kern, dither=dither, members=members, seed=seed)
    gamma0 = lattice_kernel_sum(kern, h, dx)
    x0 = prob.ref.copy()
    x = prob.x0.copy()
    mov = np.flatnonzero(prob.movable)
    assert np.array_equal(mov, np.arange(len(mov)))       # movers first (see _Problem)
    if perturb > 0:
        # optional seeded jitter of the moving particles (tests), at most half the
        # distance to the wall so that it cannot carry a particle out of its volume
        rng = np.random.default_rng(seed)
        jit = rng.uniform(-perturb, perturb, size=(len(mov), 3)) * dx
        lim = 0.5 * prob.d0[mov] / np.maximum(np.linalg.norm(jit, axis=1), 1e-300)
        x[mov] += jit * np.minimum(1.0, lim)[:, None]
    t_setup = time.perf_counter()
    before = _metrics(prob, x, gamma0, fluid.triangles, shell_tri, mov)
    t_loop = time.perf_counter()
    prob.apply_dither(x)
    d = prob.bound(x, mov, x0)
    u = np.zeros((len(mov), 3))
    hist = []
    converged = False
    it, phase, released_at, phase_start = 0, "pinned", None, 0
    old = np.empty((len(mov), 3))
    # one cell list and one set of sums, sorted and filled anew each iteration
    xi = x[:prob.n_iter]
    cells = SortedCells.build(xi, kern.support * h)
    sums = (np.empty(len(mov)), np.empty((len(mov), 3)))
    pressure = None
    if kappa > 0.0:  # the kernel sums of every row of the support (see the docstring)
        support_rows = np.arange(prob.n_iter)
        support_sums = (np.empty(prob.n_iter), np.empty((prob.n_iter, 3)))
        # the part of their sums from beyond the loop's cell list: frozen, so constant
        beyond = (_gradient_sums(kern, x, support_rows, h, dx, with_sum=True)[0]
                  - _gradient_sums(kern, xi, support_rows, h, dx, with_sum=True, cells=cells)[0])
    t_cells = t_sums = 0.0
    for it in range(1, max_iter + 1):
        ta = time.perf_counter()
        if it > 1:
            cells.refresh(xi)
        tb = time.perf_counter()
        if kappa > 0.0:
            gam_all = _gradient_sums(kern, xi, support_rows, h, dx, with_sum=True, cells=cells, out=support_sums)[0]
            pressure = (kappa, (gam_all + beyond) / gamma0 - 1.0)
        grad = _gradient_sums(kern, xi, mov, h, dx, cells=cells, out=sums, pressure=pressure)[1]
        t_cells, t_sums = t_cells + tb - ta, t_sums + time.perf_counter() - tb
        g2 = _advance(x, u, grad, d, momentum, alpha * h * h, STEP_CAP * dx, old)
        d = prob.bound(x, mov, x0)
        s2, smax = _settle(x, old, u, prob.fixed, prob.ray)
        move = math.sqrt(s2 / max(len(mov), 1)) / dx
        hist.append({"it": it, "phase": phase, "rms_step_dx": move, "max_step_dx": smax / dx,
                     "residual_rms": h * math.sqrt(g2 / max(len(mov), 1))})
        if log and (it % 25 == 0 or it == 1):
            log(f"pack it {it} ({phase}): step rms {move:.2e} dx, max {smax / dx:.2e} dx, "
                f"residual {hist[-1]['residual_rms']:.3e}")
        past = hist[-1 - window]["residual_rms"] if it - phase_start > window else math.inf
        stalled = stall > 0 and hist[-1]["residual_rms"] > (1.0 - stall) * past
        if phase == "pinned" and (move < tol or stalled or it >= max_iter // 2):
            # the staircase is gone: release the layer (see the module docstring)
            phase, released_at, phase_start = "released", it, it
            # (pull = 1 keeps every layer pinned, at thin walls too)
            thin = prob.thin_wall & (pull < 1.0)
            prob.pull = np.where(thin, pull_thin, pull)
            prob.floor = np.where(thin, floor_thin, floor)
        elif phase == "released" and (move < tol_released or stalled):
            converged = True
            break
    del cells, sums, xi      # (1.6 GiB at the paper's dx, while the metrics build their own list)
    t_after = time.perf_counter()
    after = _metrics(prob, x, gamma0, fluid.triangles, shell_tri, mov)
    t_end = time.perf_counter()
    out = ps.take(np.arange(ps.n))
    real = prob.src >= 0
    out.x[prob.src[real]] = x[real]
    _retag_walls(prob, out, x, mov)
    _retag_dithered(prob, out, x, mov)
    rep = PackReport(before, after, len(mov), int(real.sum()), it, converged,
                     f"pinned layer until the RMS displacement per iteration < {tol:g} dx, the residual "
                     f"fell < {stall:g} over {window} iterations, or max_iter / 2 (released at {released_at}), "
                     f"then on a spring (pull {pull:g}, floor {floor:g} dx/2; at walls thinner than {THIN_WALL:g} dx pull {pull_thin:g}, "
                     f"floor {floor_thin:g} dx/2) until < {tol_released:g} dx or the same residual stall "
                     f"(max_iter {max_iter})",
                     hist, time.perf_counter() - t0,
                     {"setup": t_setup - t0, "iterations": t_after - t_loop,
                      "iterations_cell_list": t_cells, "iterations_sums": t_sums,
                      "metrics": (t_loop - t_setup) + (t_end - t_after)},
                     prob.sides, int(prob.thin_wall.sum()))
    return out, rep


def _retag_dithered(prob: _Problem, ps: ParticleSet, x, mov):
    """Kind of the particles that changed sides (dithering); their phase, mass, density and
    volume from the nearest mover of their new kind that kept its side (a fluid
    particle has no wall patch or normal)."""
    a = np.flatnonzero(prob.switched)
    to_wall = prob.wall_mask[a]
    for kind, sel, mask in ((Kind.WALL, to_wall, prob.wall_mask), (Kind.FLUID, ~to_wall, prob.fluid_mask)):
        if not sel.any():
            continue
        src = np.flatnonzero(mask[mov] & ~prob.switched)
        from scipy.spatial import cKDTree
        j = prob.src[mov[src[cKDTree(x[mov[src]]).query(x[mov[a[sel]]])[1]]]]
        idx = prob.src[mov[a[sel]]]
        ps.kind[idx] = kind
        for name in ("phase", "m", "rho", "vol"):
            getattr(ps, name)[idx] = getattr(ps, name)[j]
        if kind == Kind.FLUID:
            for name in ("group", "normal"):
                if name in ps.extra:
                    ps.extra[name][idx] = 0


def _retag_walls(prob: _Problem, ps: ParticleSet, x, mov):
    """Nearest wall patch and unit normal into the fluid (lattice.py's convention)
    of the moved wall particles at their new positions (those within 2 dx of the
    wall; the deeper ones moved less than dx and keep the lattice's)."""
    rows = np.flatnonzero(prob.wall_mask[mov])
    if not len(rows) or "normal" not in ps.extra:
        return
    _, t, c = prob.faces.closest(rows, x[mov[rows]], prob.near)
    ok = t >= 0
    idx = prob.src[mov[rows[ok]]]
    n = c[ok] - ps.x[idx]
    ps.extra["normal"][idx] = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    if "group" in ps.extra:
        ps.extra["group"][idx] = prob.walls.group[t[ok]]
