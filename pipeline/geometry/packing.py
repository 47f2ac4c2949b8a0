"""Particle packing of the wall particles and the fluid layer next to the walls,
each inside its own constrained volume, so that the wall surface is not aliased
by the lattice's staircase (Dauch et al. 2017; paper section 3).

Relaxation (SPHinXsys level-set relaxation, Zhu, Zhang & Adams 2021; Negi &
Ramachandran 2021): every moving particle i is displaced down the gradient of the
kernel sum Gamma_i = sum_j V_j W_ij,

    dr_i = -alpha h^2 sum_j V_j grad_i W_ij,   |dr_i| <= 0.05 dx,   alpha = 0.2,

with the solver's kernel (``solver.kernels``) and cell-list neighbour search
(``solver.neighbours.build_neighbour_list``, radius 3h + skin, rebuilt when a
particle has moved skin/2). Surface bounding (SPHinXsys): the CAD wall surface
is a hard constraint -- a fluid particle is kept at least dx/2 inside the fluid,
a first-layer wall particle between dx/2 and 1.5 dx inside the wall (distance to the nearest wall face,
exact, :func:`pipeline.geometry.inside.closest`); with the particles pushed
against that bound the first layers settle at dx/2 on either side of the wall.
Frozen: the wall beyond its first layer (> 1.5 dx from the fluid), fluid deeper than
the band, everything within R + dx of a permeable patch (markers, buffers and
the lattice layers they are aligned with). Convergence: max |dr| < tol dx, or
``max_iter``.

Quality (before and after): kernel sum Gamma / Gamma_lattice - 1 (spread) in the
fluid interior and within R of the wall (fluid and first wall layer), zero-order
residual h |sum_j V_j grad W_ij|, distance of the first wall layer and first
fluid layer to the CAD surface relative to dx/2, and the particles that left
their volume (exact inside tests; must be 0).

References
----------
Dauch, Braun, Wieth, Chaussonnet, Keller, Koch, Bauer (2017), Computation of
liquid and gaseous flows in complex geometries using SPH (CAD2SPH packing);
Zhu, Zhang & Adams (2021), CAD-compatible body-fitted particle generator,
J. Comput. Phys.; Negi & Ramachandran (2021), Comput. Phys. Commun.;
validation-data.md sections 0.1 and 3.5 (targets).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from solver.kernels import get_kernel
from solver.neighbours import Box, build_neighbour_list, estimate_capacity
from solver.particles import Kind, ParticleSet

from .inside import TriGrid, closest, contains_binned
from .patches import PatchedMesh


def _make_sums(kernel):
    w, dw = kernel.w, kernel.dw

    @nb.njit(cache=False, parallel=True)
    def sums(x, idx, nbr, count, h, norm, vol, gam, grad):
        for a in nb.prange(idx.size):
            i = idx[a]
            g = vol * w(0.0, h, norm)
            gx = 0.0
            gy = 0.0
            gz = 0.0
            for s in range(count[i]):
                j = nbr[i, s]
                dx_ = x[i, 0] - x[j, 0]
                dy_ = x[i, 1] - x[j, 1]
                dz_ = x[i, 2] - x[j, 2]
                r = math.sqrt(dx_ * dx_ + dy_ * dy_ + dz_ * dz_)
                g += vol * w(r, h, norm)
                if r > 0.0:
                    f = vol * dw(r, h, norm) / r
                    gx += f * dx_
                    gy += f * dy_
                    gz += f * dz_
            gam[a] = g
            grad[a, 0] = gx
            grad[a, 1] = gy
            grad[a, 2] = gz
    return sums


def lattice_kernel_sum(kernel, h: float, dx: float) -> float:
    """dx^3 sum_j W on a perfect cubic lattice (validation-data.md 0.1: 0.999980 at h = dx)."""
    n = int(math.ceil(kernel.support * h / dx)) + 1
    g = np.arange(-n, n + 1) * dx
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    r = np.sqrt(X**2 + Y**2 + Z**2).ravel()
    norm = kernel.norm(3, h)
    return float(dx**3 * sum(kernel.w(float(ri), h, norm) for ri in r))


@dataclass
class PackReport:
    before: dict
    after: dict
    n_moving: int
    n_support: int
    iterations: int
    converged: bool
    residual_history: list = field(default_factory=list)
    wall_s: float = 0.0


class _Problem:
    """The packing sub-problem: support particles near the walls, which of them move."""

    def __init__(self, ps: ParticleSet, fluid: PatchedMesh, dx, h, R, band, kernel):
        self.dx, self.h, self.R = dx, h, R
        self.kernel = kernel
        walls = fluid.submesh(fluid.wall_groups())
        self.wall_normals = walls.face_normals()
        reach = band + kernel.support * h + dx
        self.reach = reach
        sel_grid = TriGrid(walls.triangles, cell=max(reach / 3, dx), reach=reach)
        d, t, _ = closest(sel_grid, ps.x, reach)
        del sel_grid
        # the bounding step only needs faces within dx (particles move <= 0.1 dx per step)
        self.near = 2.0 * dx
        self.grid = TriGrid(walls.triangles, cell=dx, reach=self.near)
        self.metric_grid = TriGrid(walls.triangles, cell=max(reach / 3, dx), reach=reach)
        cand = (ps.kind != Kind.MARKER) & (t >= 0)
        perm = fluid.submesh(fluid.permeable_groups())
        near_perm = np.zeros(ps.n, bool)
        if len(perm.faces):
            pg = TriGrid(perm.triangles, cell=max((R + 2 * dx) / 3, dx), reach=R + 2 * dx)
            dp, tp, _ = closest(pg, ps.x, R + 2 * dx)
            near_perm = tp >= 0
        self.sup = np.flatnonzero(cand)
        k = ps.kind[self.sup]
        ds = d[self.sup]
        fl = k == Kind.FLUID
        wl = k == Kind.WALL
        self.side = np.where(fl, -1.0, 1.0)
        # fluid within the band moves; of the wall only the first layer (d < 1.5 dx) moves,
        # kept in [dx/2, 1.5 dx] so the deeper wall layers stay a complete lattice
        self.movable = ((fl & (ds < band)) | (wl & (ds < 1.5 * dx))) & ~near_perm[self.sup]
        self.fluid_mask, self.wall_mask = fl, wl
        self.near_perm = near_perm[self.sup]

    def distances(self, x):
        """Distance to the nearest wall face, capped at dx (t = -1 beyond)."""
        return closest(self.grid, x, self.near)

    def far_distances(self, x):
        return closest(self.metric_grid, x, self.reach)


def _metrics(prob: _Problem, x, sums, gamma0) -> dict:
    dx, h, R = prob.dx, prob.h, prob.R
    box = Box.make(x.min(0) - 1e-9, x.max(0) + 1e-9, [False] * 3)
    radius = prob.kernel.support * h
    nl = build_neighbour_list(x, box, radius, estimate_capacity(3, radius, dx))
    d, t, c = prob.far_distances(x)
    # evaluate only where the support is complete: away from the band's outer edge
    full = (d < prob.reach - radius - dx) & ~prob.near_perm
    idx = np.flatnonzero(full & ((prob.fluid_mask & (d < prob.reach - radius - dx)) |
                                 (prob.wall_mask & (d < dx))))
    gam = np.empty(len(idx))
    grad = np.empty((len(idx), 3))
    sums(x, idx.astype(np.int64), nl.nbr, nl.count, h, prob.kernel.norm(3, h), dx**3, gam, grad)
    dev = gam / gamma0 - 1.0
    res = h * np.linalg.norm(grad, axis=1)
    di = d[idx]
    fl = prob.fluid_mask[idx]
    groups = {"interior": fl & (di > R), "near_wall_fluid": fl & (di <= R), "first_wall_layer": ~fl}
    out = {}
    for name, sel in groups.items():
        if sel.any():
            out[name] = {"n": int(sel.sum()), "kernel_sum_dev_max": float(np.abs(dev[sel]).max()),
                         "kernel_sum_dev_rms": float(np.sqrt((dev[sel] ** 2).mean())),
                         "residual_rms": float(np.sqrt((res[sel] ** 2).mean()))}
    # distance of the first layers to the CAD surface, relative to dx/2
    m = ~prob.near_perm
    for name, mask in (("first_wall_layer", prob.wall_mask), ("first_fluid_layer", prob.fluid_mask)):
        sel = m & mask & (d < dx)
        if sel.any():
            e = (d[sel] - 0.5 * dx) / dx
            out.setdefault(name, {}).update({"n_layer": int(sel.sum()),
                                             "surface_dist_minus_half_dx_rms": float(np.sqrt((e**2).mean())),
                                             "surface_dist_min": float(d[sel].min() / dx)})
    return out


def pack(ps: ParticleSet, fluid: PatchedMesh, shell_tri: np.ndarray, *, dx: float, h: float, R: float,
         kernel: str = "quintic", band: float | None = None, alpha: float = 0.2, max_iter: int = 200,
         tol: float = 1e-3, skin: float | None = None, perturb: float = 0.0, seed: int = 0,
         log=None) -> tuple[ParticleSet, PackReport]:
    """Pack the near-wall particles of ``ps`` (see the module docstring); returns a
    new ParticleSet and the report. Deterministic for a given ``seed``."""
    t0 = time.perf_counter()
    kern = get_kernel(kernel)
    band = R if band is None else band
    skin = 1.0 * dx if skin is None else skin
    prob = _Problem(ps, fluid, dx, h, R, band, kern)
    sums = _make_sums(kern)
    gamma0 = lattice_kernel_sum(kern, h, dx)
    x = ps.x[prob.sup].copy()
    mov = np.flatnonzero(prob.movable)
    if perturb > 0:  # optional seeded jitter of the moving particles (tests)
        rng = np.random.default_rng(seed)
        x[mov] += rng.uniform(-perturb, perturb, size=(len(mov), 3)) * dx
        _bound(prob, x, mov)
    before = _metrics(prob, x, sums, gamma0)
    radius = kern.support * h + skin
    norm = kern.norm(3, h)
    x_ref = x.copy()
    nl = None
    hist = []
    converged = False
    it = 0
    gam = np.empty(len(mov))
    grad = np.empty((len(mov), 3))
    for it in range(1, max_iter + 1):
        if nl is None or np.max(np.linalg.norm(x[mov] - x_ref[mov], axis=1)) > 0.5 * skin:
            box = Box.make(x.min(0) - 1e-9, x.max(0) + 1e-9, [False] * 3)
            nl = build_neighbour_list(x, box, radius, estimate_capacity(3, radius, dx))
            x_ref = x.copy()
        sums(x, mov.astype(np.int64), nl.nbr, nl.count, h, norm, dx**3, gam, grad)
        step = -alpha * h * h * grad
        mag = np.linalg.norm(step, axis=1)
        cap = 0.05 * dx
        step *= np.minimum(1.0, cap / np.maximum(mag, 1e-300))[:, None]
        x[mov] += step
        _bound(prob, x, mov)
        move = float(np.max(np.linalg.norm(step, axis=1)) / dx) if len(mov) else 0.0
        hist.append({"it": it, "max_step_dx": move, "residual_rms": float(h * np.sqrt((grad**2).sum(1).mean()))})
        if log and (it % 20 == 0 or it == 1):
            log(f"pack it {it}: max step {move:.2e} dx, residual {hist[-1]['residual_rms']:.3e}")
        if move < tol:
            converged = True
            break
    after = _metrics(prob, x, sums, gamma0)
    out = ps.take(np.arange(ps.n))
    out.x[prob.sup] = x
    # escapes: exact inside tests of every moved particle
    fl = prob.fluid_mask[mov]
    xm = x[mov]
    in_fluid = contains_binned(fluid.triangles, xm)
    in_shell = contains_binned(shell_tri, xm)
    esc_f = int((fl & ~in_fluid).sum())
    esc_w = int((~fl & (in_fluid | ~in_shell)).sum())
    after["escaped"] = {"fluid": esc_f, "wall": esc_w}
    before["escaped"] = {"fluid": 0, "wall": 0}
    rep = PackReport(before, after, len(mov), len(prob.sup), it, converged, hist,
                     time.perf_counter() - t0)
    return out, rep


def _bound(prob: _Problem, x, mov):
    """Surface bounding: keep each moving particle >= dx/2 on its own side of the
    nearest wall face (projection along the face-to-particle direction)."""
    xm = x[mov]
    d, t, c = prob.distances(xm)
    side = prob.side[mov]
    ok = t >= 0
    n = np.zeros_like(xm)
    n[ok] = prob.wall_normals[t[ok]]
    rel = xm - c
    s = np.einsum("ij,ij->i", rel, n)
    wrong = ok & (np.sign(s) != side)
    near = ok & (d < 0.5 * prob.dx)
    far = ok & (side > 0) & (d > 1.5 * prob.dx)
    fix = wrong | near | far
    if fix.any():
        u = rel[fix] / np.maximum(d[fix, None], 1e-300)
        u[wrong[fix]] = (n[fix] * side[fix, None])[wrong[fix]]
        u[np.einsum("ij,ij->i", u, n[fix]) * side[fix] < 0] *= -1
        target = np.where(far[fix], 1.5, 0.5) * prob.dx
        xm[fix] = c[fix] + target[:, None] * u
        x[mov] = xm
