"""From the scene's physics switches to the ordered passes of one evaluation:

    neighbour list -> summation density (eq 3) -> EOS (eq 7) -> walls (Adami 2012)
        -> [surface tension: colour gradient -> curvature -> CSF force, eq 5d]
        -> forces (eq 5) -> dt (eq 9)

Between particles of different phases the pressure force is one of the interface
forms of :mod:`solver.terms.interface` (Hu & Adams 2006 by default) or eq 5a.

The force pass is compiled per combination of switches: a term that is off is not
in the compiled code (the flags are compile-time constants of the closure), so a
scene without viscosity does no viscous work.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .config import SolverConfig
from .kernels import PAIR_FASTMATH, get_kernel, kernel_dw, kernel_w_dw
from .neighbours import (NeighbourList, build_neighbour_list, estimate_capacity, n_row_chunks, row_chunk,
                         row_separations)
from .parallel.comm import SerialComm
from .particles import Kind, ParticleSet
from .ramps import ramp_factor
from .terms.density import (continuity_pair, delta_diffusion_pair, make_renormalised_density_gradient,
                             make_summation_density)
from .terms.eos import apply_eos
from .terms.pressure import pressure_pair
from .terms.interface import density_weighted_pressure_pair, number_density_pressure_pair
from .terms.shifting import shifting_weight
from .terms.surface_tension import csf_force, make_colour_gradient, make_curvature
from .terms.walls import escaped_through_walls, make_wall_state
from .terms.viscosity import cleary_pair, morris_pair, szewc_viscosity_numerator, viscous_denominator
from .timestep import eq9_limits, time_step

_PASS_CACHE: dict = {}
#: normals with |grad c| <= NORMAL_EPS / h are unreliable (Morris 2000; see
#: solver.terms.surface_tension.make_curvature)
NORMAL_EPS = 0.01


def make_force_pass(kernel_name: str, dim: int, viscosity: str | None, gravity: bool, shifting: bool,
                    continuity: bool, surface_tension: bool = False, interface: str | None = None):
    """Gather pass over the neighbour list: dv_a/dt = (f_p + f_v + f_st) / rho_a + g (eq 4);
    with shifting, grad C_a and grad v_a for :mod:`solver.terms.shifting`; with the
    continuity density, d rho_a / dt including the delta-SPH diffusive term; with
    ``surface_tension``, the CSF force per volume ``fst`` (eq 5d, computed before);
    with ``interface`` ("hu_adams" | "density_weighted"), pairs of different phases use
    that pressure form of :mod:`solver.terms.interface` instead of eq 5a."""
    key = (kernel_name, dim, viscosity, gravity, shifting, continuity, surface_tension, interface)
    if key in _PASS_CACHE:
        return _PASS_CACHE[key]
    kern = get_kernel(kernel_name)
    KID = kern.id  # the kernel by number, not its dispatcher: see kernels.kernel_w
    VISC = viscosity is not None
    MORRIS = viscosity == "morris"
    GRAV, SHIFT, CONT = gravity, shifting, continuity
    ST = surface_tension
    DIM = dim  # a constant of the compiled code: 2D does no work on a third component
    HU_ADAMS, WEIGHTED = interface == "hu_adams", interface == "density_weighted"

    @nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
    def force_pass(x, v, m, rho, p, vol, kind, phase, mu, nbr, count, h, norm, length,
                   periodic, K, eta2, g, w_dx, shift_A, shift_n, delta, c_phase, v_visc, noslip,
                   wall_normal, fst, grad_rho, acc, gradc, gradv, drho):
        n = x.shape[0]
        dim = DIM
        for c in nb.prange(n_row_chunks(n)):
            # pair geometry and kernel of a row first, in loops LLVM vectorises
            # (neighbours.row_separations): separations, |r|; gw = dW/dr / r, W (shifting),
            # 1 / viscous denominator
            sep = np.empty((4, nbr.shape[1]))
            kw = np.empty((3, nbr.shape[1]))
            start, stop = row_chunk(c, n)
            for i in range(start, stop):
                if kind[i] != 0:
                    for k in range(dim):
                        acc[i, k] = 0.0
                    continue
                ai0 = 0.0
                ai1 = 0.0
                ai2 = 0.0
                # shifting accumulators: grad C (c*) and grad v (g<l><k> = d v_l / d x_k)
                c0 = 0.0
                c1 = 0.0
                c2 = 0.0
                g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
                mu_i = mu[phase[i]]
                drho_i = 0.0
                c_i = c_phase[phase[i]]
                vi0 = v[i, 0]
                vi1 = v[i, 1] if dim > 1 else 0.0
                vi2 = v[i, 2] if dim > 2 else 0.0
                cnt = count[i]
                row_separations(x, i, nbr, cnt, dim, length, periodic, sep)
                rho_i = rho[i]
                for jj in range(cnt):
                    r = sep[3, jj]
                    if SHIFT:
                        w_ab, dw = kernel_w_dw(KID, r, h, norm)
                        kw[1, jj] = w_ab
                    else:
                        dw = kernel_dw(KID, r, h, norm)
                    if VISC:  # one reciprocal for 1/r and the viscous denominator (terms.viscosity)
                        den = viscous_denominator(rho_i, rho[nbr[i, jj]], r * r, eta2)
                        inv = 1.0 / (r * den)
                        kw[0, jj] = dw * den * inv
                        kw[2, jj] = r * inv
                    else:
                        kw[0, jj] = dw / r
                for jj in range(cnt):
                    j = nbr[i, jj]
                    d0 = sep[0, jj]
                    d1 = sep[1, jj] if dim > 1 else 0.0
                    d2 = sep[2, jj] if dim > 2 else 0.0
                    r2 = sep[3, jj] * sep[3, jj]
                    gw = kw[0, jj]  # grad_a W_ab = r_ab * gw
                    if SHIFT:
                        w_ab = kw[1, jj]
                    if VISC:
                        inv_den = kw[2, jj]
                    p_j = p[j]
                    front = True
                    if kind[j] == 1:
                        # a wall particle seen from behind its face (a wall thinner than R):
                        # its Adami state is the other face's (terms.walls), so it completes
                        # a's support at a's own pressure and exerts no shear
                        sd = d0 * wall_normal[j, 0]
                        if dim > 1:
                            sd += d1 * wall_normal[j, 1]
                        if dim > 2:
                            sd += d2 * wall_normal[j, 2]
                        if sd < 0.0:
                            p_j = p[i]
                            front = False
                    if HU_ADAMS and phase[j] != phase[i]:
                        s = number_density_pressure_pair(p[i], p_j, vol[i], vol[j])
                    elif WEIGHTED and phase[j] != phase[i]:
                        s = density_weighted_pressure_pair(p[i], p_j, rho[i], rho[j], vol[i], vol[j])
                    else:
                        s = pressure_pair(p[i], p_j, vol[j])
                    if CONT or SHIFT:
                        u0 = vi0 - v[j, 0]
                        u1 = vi1 - v[j, 1] if dim > 1 else 0.0
                        u2 = vi2 - v[j, 2] if dim > 2 else 0.0
                    if CONT:
                        drho_i += continuity_pair(rho[i], vol[j], (u0 * d0 + u1 * d1 + u2 * d2) * gw)
                        # walls take part: their Adami density continues the hydrostatic profile,
                        # so the one-sided sum of the Molteni term does not erode it
                        if kind[j] <= 1:
                            drho_i += delta_diffusion_pair(delta, h, c_i, rho[i], rho[j], vol[j], gw)
                            # Antuono 2010 correction -(<grad rho>_a + <grad rho>_b) of psi_ab;
                            # a wall continues the fluid's field, so it takes the fluid's gradient
                            jj_ = np.int64(j) if kind[j] == 0 else np.int64(i)
                            gsum = (grad_rho[i, 0] + grad_rho[jj_, 0]) * d0
                            if dim > 1:
                                gsum += (grad_rho[i, 1] + grad_rho[jj_, 1]) * d1
                            if dim > 2:
                                gsum += (grad_rho[i, 2] + grad_rho[jj_, 2]) * d2
                            drho_i -= delta * h * c_i * vol[j] * gsum * gw
                    if VISC and noslip[j] and front:
                        # v_visc: v, or the virtual no-slip velocity of a wall (terms.walls)
                        w0 = vi0 - v_visc[j, 0]
                        w1 = vi1 - v_visc[j, 1] if dim > 1 else 0.0
                        w2 = vi2 - v_visc[j, 2] if dim > 2 else 0.0
                        mu_num = szewc_viscosity_numerator(rho[i], rho[j], mu_i, mu[phase[j]])
                        if MORRIS:
                            sm = morris_pair(vol[j], mu_num, r2, gw, inv_den)
                            ai0 += sm * w0
                            ai1 += sm * w1
                            ai2 += sm * w2
                        else:
                            s += cleary_pair(K, vol[j], mu_num, w0 * d0 + w1 * d1 + w2 * d2, inv_den)
                    s *= gw
                    ai0 += s * d0
                    ai1 += s * d1
                    ai2 += s * d2
                    if SHIFT:
                        cw = vol[j] * gw * shifting_weight(w_ab, w_dx, shift_A, shift_n)
                        c0 += cw * d0
                        c1 += cw * d1
                        c2 += cw * d2
                        gv = -vol[j] * gw  # (v_b - v_a) = -u
                        g00 += gv * u0 * d0
                        g01 += gv * u0 * d1
                        g02 += gv * u0 * d2
                        g10 += gv * u1 * d0
                        g11 += gv * u1 * d1
                        g12 += gv * u1 * d2
                        g20 += gv * u2 * d0
                        g21 += gv * u2 * d1
                        g22 += gv * u2 * d2
                if SHIFT:
                    cc = (c0, c1, c2)
                    gg = ((g00, g01, g02), (g10, g11, g12), (g20, g21, g22))
                    for k in range(dim):
                        gradc[i, k] = cc[k]
                        for l in range(dim):
                            gradv[i, l, k] = gg[l][k]
                if CONT:
                    drho[i] = drho_i
                if ST:
                    ai0 += fst[i, 0]
                    ai1 += fst[i, 1] if dim > 1 else 0.0
                    ai2 += fst[i, 2] if dim > 2 else 0.0
                inv_rho = vol[i] / m[i]
                acc[i, 0] = ai0 * inv_rho
                if dim > 1:
                    acc[i, 1] = ai1 * inv_rho
                if dim > 2:
                    acc[i, 2] = ai2 * inv_rho
                if GRAV:
                    for k in range(dim):
                        acc[i, k] += g[k]

    _PASS_CACHE[key] = force_pass
    return force_pass


@dataclass
class Evaluation:
    """Outputs of one evaluation besides the particle fields it updates."""

    nl: NeighbourList
    dt_limits: np.ndarray
    gradc: np.ndarray
    gradv: np.ndarray
    #: fluid rows that went through a wall (terms.walls.escaped_through_walls); None in a
    #: run without wall normals
    escaped: np.ndarray | None = None


class Scheme:
    """The passes a :class:`SolverConfig` asks for, ready to evaluate a ParticleSet."""

    def __init__(self, cfg: SolverConfig):
        self.cfg = cfg
        kern = get_kernel(cfg.kernel)
        self.kernel = kern
        self.radius = kern.support * cfg.h
        self.norm = kern.norm(cfg.dim, cfg.h)
        self.capacity = estimate_capacity(cfg.dim, self.radius, cfg.dx)
        self.density_pass = make_summation_density(kern.id, cfg.dim)
        self.density_gradient = make_renormalised_density_gradient(kern.id, cfg.dim)
        self.wall_state = make_wall_state(kern.id, cfg.dim)
        self.slip = np.asarray(cfg.wall_slip, dtype=np.bool_)
        self.continuity = cfg.density == "continuity"
        if cfg.interface_pressure not in ("hu_adams", "density_weighted", "eq5a"):
            raise ValueError(f"unknown interface_pressure {cfg.interface_pressure!r}; "
                             "known: 'hu_adams', 'density_weighted', 'eq5a'")
        multiphase = len(cfg.phases.names) > 1
        self.surface_tension = bool(cfg.surface_tension)
        self.force_pass = make_force_pass(cfg.kernel, cfg.dim, cfg.viscosity_model if cfg.viscosity else None,
                                          cfg.gravity is not None,
                                          cfg.shifting is not None, self.continuity,
                                          self.surface_tension,
                                          cfg.interface_pressure
                                          if multiphase and cfg.interface_pressure != "eq5a" else None)
        if self.surface_tension:
            self.colour_gradient = make_colour_gradient(kern.id, cfg.dim)
            self.curvature = make_curvature(kern.id, cfg.dim)
        self.K = 2.0 * (cfg.dim + 2)
        self.eta2 = 0.01 * cfg.h**2
        self.g = np.zeros(cfg.dim) if cfg.gravity is None else np.asarray(cfg.gravity, float)
        # the body force that wall pressure (Adami eq. 27) balances: along a periodic
        # axis no mean pressure gradient exists (a body-force driven channel), so that
        # component is balanced by wall shear, not pressure
        self.g_wall = np.where(cfg.box.periodic, 0.0, self.g)
        self.time = 0.0  # set by the run loop: the gravity ramp depends on it
        self.w_dx = float(kern.w(cfg.dx, cfg.h, self.norm))
        sh = cfg.shifting
        self.shift_A = sh.A if sh else 0.0
        self.shift_n = float(sh.n) if sh else 1.0
        self.pairs_per_eval = 0
        self._last_list: NeighbourList | None = None
        #: reductions over ranks (solver.parallel.scheme.DistributedScheme sets MPI's)
        self.comm = SerialComm()
        self.boundaries = None
        if cfg.permeable:
            from .boundaries.permeable import PermeableBoundaries
            self.boundaries = PermeableBoundaries(cfg.permeable, cfg.dim, cfg.dx, self.radius,
                                                  cfg.phases, kern.id, cfg.h, self.norm)

    def neighbours(self, ps: ParticleSet) -> NeighbourList:
        # the previous evaluation's list is dead once a new one is asked for: reuse its memory
        nl = build_neighbour_list(ps.x, self.cfg.box, self.radius, self.capacity,
                                  passive=ps.kind == Kind.MARKER, n_rows=self.owned_rows(ps),
                                  reuse=self._last_list)
        self.capacity = max(self.capacity, nl.nbr.shape[1])
        self._last_list = nl
        return nl

    def gravity_factor(self) -> float:
        """Gravity switched on smoothly over ``gravity_ramp`` seconds (Adami et al. 2012
        sec. 6, as in PySPH's hydrostatic_tank): f = [sin((t/t_d - 1/2) pi) + 1] / 2."""
        return ramp_factor(self.time, self.cfg.gravity_ramp)

    def evaluate(self, ps: ParticleSet, v_eval: np.ndarray) -> Evaluation:
        """Density, pressure and accelerations (``ps.extra['a']``) at the current
        positions, with velocities ``v_eval`` in the viscous term."""
        cfg, ph = self.cfg, self.cfg.phases
        gf = self.gravity_factor()
        nl = self.neighbours(ps)
        box = cfg.box
        if self.continuity:  # rho is integrated in time (see integrator); V = m / rho
            np.divide(ps.m, ps.rho, out=ps.vol)
        else:
            self.summation_density(ps, nl)
        apply_eos(ps.rho, ps.phase, ph.rho0, ph.c, ph.gamma, ph.p_back, ps.p)
        walls = ps.kind == Kind.WALL
        noslip = np.ones(ps.n, np.int8)
        # wall normals (into the fluid, from the CAD); none: every fluid neighbour is in front
        nrm = ps.extra.get("normal")
        if nrm is None:
            nrm = np.zeros((ps.n, cfg.dim))
        if walls.any():
            v_visc = np.empty_like(v_eval)
            self.wall_state(ps.x, v_eval, ps.rho, ps.p, ps.m, ps.vol, ps.kind, ps.phase, nrm, nl.nbr,
                            nl.count, cfg.h, self.norm, box.length, box.periodic, self.g_wall * gf, ph.rho0,
                            ph.c, ph.gamma, ph.p_back, v_visc)
            if self.slip.any():
                group = ps.extra["group"]
                noslip[walls] = ~self.slip[group[walls]]
        else:
            v_visc = v_eval
        self.refresh_ghosts("walls", (ps.rho, ps.p, ps.vol, v_visc))
        if self.boundaries is not None:  # markers record, buffers take their state
            self.boundaries.time = self.time
            self.boundaries.impose(ps, nl, v_eval, box,
                                   sync=lambda arrays: self.refresh_ghosts("markers", arrays))
            self.refresh_ghosts("buffers", (ps.v, ps.p, ps.rho, ps.vol, v_eval))
        acc = ps.extra.setdefault("a", np.zeros((ps.n, cfg.dim)))
        if self.surface_tension:
            fst = self.surface_tension_force(ps, nl)
        else:
            fst = np.empty((0, cfg.dim))
        shape_c = (ps.n, cfg.dim) if cfg.shifting else (0, cfg.dim)
        gradc = np.empty(shape_c)
        gradv = np.empty((shape_c[0], cfg.dim, cfg.dim))
        drho = ps.extra.setdefault("drho", np.zeros(ps.n)) if self.continuity else np.empty(0)
        grad_rho = np.zeros((ps.n if self.continuity else 0, cfg.dim))
        if self.continuity and cfg.delta > 0:
            self.density_gradient(ps.x, ps.rho, ps.vol, ps.kind, nl.nbr, nl.count, cfg.h, self.norm,
                                  box.length, box.periodic, grad_rho)
            self.refresh_ghosts("density_gradient", (grad_rho,))
        self.force_pass(ps.x, v_eval, ps.m, ps.rho, ps.p, ps.vol, ps.kind, ps.phase, ph.mu,
                        nl.nbr, nl.count, cfg.h, self.norm, box.length, box.periodic, self.K,
                        self.eta2, self.g * gf, self.w_dx, self.shift_A, self.shift_n, cfg.delta, ph.c,
                        v_visc, noslip, nrm, fst, grad_rho, acc, gradc, gradv, drho)
        limits = self.dt_limits(v_eval, acc, ps.rho, ps.phase, ps.kind)
        # pairs really evaluated: neighbour search candidates aside, density + force passes
        self.pairs_per_eval = (4 if self.surface_tension else 2) * nl.n_pairs
        escaped = None
        if "normal" in ps.extra:
            escaped = np.zeros(ps.n, np.bool_)
            if walls.any():
                escaped_through_walls(ps.x, ps.kind, nrm, nl.nbr, nl.count, self.owned_rows(ps),
                                      self.radius, box.length, box.periodic, escaped)
        return Evaluation(nl, limits, gradc, gradv, escaped)

    def summation_density(self, ps: ParticleSet, nl: NeighbourList, count=None) -> None:
        """Eq 3 into ``ps.rho``, ``ps.vol`` over the rows whose neighbours ``count``
        lists (default all), then the ghost refresh (a distributed run overlaps the two,
        solver.parallel.scheme)."""
        box = self.cfg.box
        self.density_pass(ps.x, ps.m, nl.nbr, nl.count if count is None else count, self.cfg.h,
                          self.norm, box.length, box.periodic, ps.rho, ps.vol)
        if count is None:
            self.refresh_ghosts("density", (ps.rho, ps.vol))

    def owned_rows(self, ps: ParticleSet) -> int:
        """Rows that get neighbour lists: all here; a distributed run's owned rows (its
        halo rows have empty lists, so every pass does no work on them)."""
        return ps.n

    def refresh_ghosts(self, stage: str, arrays) -> None:
        """Hook after a pass whose results ``arrays`` are read at neighbours: a
        distributed run (solver.parallel.scheme) updates here the rows of its halo
        particles from their owners. Every pass whose output a later pass reads at
        neighbour j needs one. Serial: nothing to do."""

    def dt_limits(self, v, a, rho, phase, kind) -> np.ndarray:
        """Per-criterion minima of eq 9 (a distributed run: over owned rows, all ranks)."""
        cfg, ph = self.cfg, self.cfg.phases
        return eq9_limits(v, a, rho, phase, kind, ph.rho0, ph.c, ph.gamma, ph.mu, ph.sigma, cfg.h,
                          *cfg.C, cfg.viscosity, cfg.surface_tension)

    def _field(self, ps: ParticleSet, name: str, shape: tuple) -> np.ndarray:
        arr = ps.extra.get(name)
        if arr is None or arr.shape != shape:
            arr = ps.extra[name] = np.zeros(shape)
        return arr

    def surface_tension_force(self, ps: ParticleSet, nl: NeighbourList) -> np.ndarray:
        """CSF force per volume (eq 5d) into ``ps.extra['fst']``, with the curvature
        ``kappa`` and colour gradient ``gradc_st`` beside it (output fields)."""
        cfg, box = self.cfg, self.cfg.box
        n, d = ps.n, cfg.dim
        gradc = self._field(ps, "gradc_st", (n, d))
        sgradc = np.empty((n, d))
        kappa = self._field(ps, "kappa", (n,))
        fst = self._field(ps, "fst", (n, d))
        self.colour_gradient(ps.x, ps.rho, ps.vol, ps.kind, ps.phase, cfg.phases.sigma_pair,
                             nl.nbr, nl.count, cfg.h, self.norm, box.length, box.periodic,
                             gradc, sgradc)
        self.refresh_ghosts("colour_gradient", (gradc,))
        self.curvature(ps.x, ps.vol, ps.kind, ps.phase, gradc, nl.nbr, nl.count, cfg.h,
                       self.norm, box.length, box.periodic, NORMAL_EPS, kappa)
        csf_force(ps.kind, kappa, sgradc, fst)
        return fst

    def dt(self, ev: Evaluation) -> tuple[float, str]:
        if self.cfg.dt_fixed is not None:
            return self.cfg.dt_fixed, "fixed"
        return time_step(ev.dt_limits)
