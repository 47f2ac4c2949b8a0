"""Predictor-corrector time integration of eq 4 (kick-drift-kick form).

    predictor: v* = v^n + dt/2 a^n,   x^{n+1} = x^n + dt v*
    evaluate:  a^{n+1} = a(x^{n+1}, v* + dt/2 a^n)          (one evaluation per step)
    corrector: v^{n+1} = v* + dt/2 a^{n+1}

Second order and time-reversible for conservative forces (Verlet); the viscous
term sees the predicted end-of-step velocity. Only fluid particles move.

With the continuity density (delta-SPH option) rho is integrated by Heun's
predictor-corrector: rho* = rho^n + dt drho^n, rho^{n+1} = rho^n + dt/2 (drho^n + drho^{n+1}).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .neighbours import wrap_into_box
from .particles import ParticleSet
from .scheme import Evaluation, Scheme
from .terms.eos import apply_eos
from .terms.shifting import apply_shift, max_fluid_speed


@nb.njit(cache=True, parallel=True)
def _predict(x, v, a, kind, dt, lo, length, periodic, v_eval):
    n, dim = x.shape
    for i in nb.prange(n):
        for k in range(dim):
            if kind[i] == 0:
                v[i, k] += 0.5 * dt * a[i, k]
            if kind[i] <= 2:  # fluid; walls and buffers move at their prescribed velocity
                x[i, k] += dt * v[i, k]
                if periodic[k]:
                    x[i, k] = wrap_into_box(x[i, k], lo[k], length[k])
            v_eval[i, k] = v[i, k] + 0.5 * dt * a[i, k] if kind[i] == 0 else v[i, k]


@nb.njit(cache=True, parallel=True)
def _correct(v, a, kind, dt):
    n, dim = v.shape
    for i in nb.prange(n):
        if kind[i] == 0:
            for k in range(dim):
                v[i, k] += 0.5 * dt * a[i, k]


@nb.njit(cache=True, parallel=True)
def _density_predict(rho, drho, kind, dt, rho_n, drho_n):
    """Heun predictor of the continuity density, rho* = rho^n + dt drho^n (fluid), keeping
    rho^n and drho^n for the corrector."""
    for i in nb.prange(rho.size):
        rho_n[i] = rho[i]
        drho_n[i] = drho[i]
        if kind[i] == 0:
            rho[i] += dt * drho[i]


@nb.njit(cache=True, parallel=True)
def _density_correct(rho, drho, kind, dt, rho_n, drho_n, m, vol):
    """rho^{n+1} = rho^n + dt/2 (drho^n + drho^{n+1}) (fluid); V = m / rho (all)."""
    for i in nb.prange(rho.size):
        if kind[i] == 0:
            rho[i] = rho_n[i] + 0.5 * dt * (drho_n[i] + drho[i])
        vol[i] = m[i] / rho[i]


class PredictorCorrector:
    def __init__(self, scheme: Scheme):
        self.scheme = scheme
        #: fluid mass through each permeable patch in the last step, and "excluded"
        self.flux: dict = {}
        self.excluded = 0  # fluid particles excluded in the last step after going through a wall

    def start(self, ps: ParticleSet) -> Evaluation:
        """Initial evaluation (t = 0): density, pressure, a^0."""
        return self.scheme.evaluate(ps, ps.v)

    def step(self, ps: ParticleSet, dt: float) -> Evaluation:
        cfg = self.scheme.cfg
        box = cfg.box
        a = ps.extra["a"]
        v_eval = np.empty_like(ps.v)
        _predict(ps.x, ps.v, a, ps.kind, dt, box.lo, box.length, box.periodic, v_eval)
        self.flux = {}
        self.excluded = 0
        bnd = self.scheme.boundaries
        if bnd is not None:  # inflow/outflow changes the particle count: redo v_eval
            bnd.dt = dt
            bnd.constrain_buffers(ps, dt)
            self.flux = bnd.update_topology(ps)
            a = ps.extra["a"]
            v_eval = ps.v + np.where(ps.kind[:, None] == 0, 0.5 * dt * a, 0.0)
        if self.scheme.continuity:
            rho_n, drho_n = np.empty_like(ps.rho), np.empty_like(ps.rho)
            _density_predict(ps.rho, ps.extra["drho"], ps.kind, dt, rho_n, drho_n)
        ev = self.scheme.evaluate(ps, v_eval)
        _correct(ps.v, ps.extra["a"], ps.kind, dt)
        if self.scheme.continuity:
            _density_correct(ps.rho, ps.extra["drho"], ps.kind, dt, rho_n, drho_n, ps.m, ps.vol)
            ph = cfg.phases
            apply_eos(ps.rho, ps.phase, ph.rho0, ph.c, ph.gamma, ph.p_back, ps.p)
        if cfg.shifting is not None:
            self._shift(ps, ev, dt)
        self._exclude_escaped(ps, ev)
        return ev

    def _exclude_escaped(self, ps: ParticleSet, ev: Evaluation) -> None:
        """Fluid particles that went through a wall (``ev.escaped``, found in the
        evaluation: terms.walls.escaped_through_walls) leave the run, as DualSPHysics
        excludes its particles that leave the domain, so that one stray particle does not
        stop it; their mass is booked as the flux "excluded" (the run's mass balance
        stays exact; solve.json reports it)."""
        if ev.escaped is None:
            return
        out = ev.escaped
        # the key on every rank of a run with wall normals (the flux sums are collective)
        self.flux["excluded"] = -float(ps.m[out].sum())
        if out.any():
            self.excluded = int(out.sum())
            ps.reorder(np.nonzero(~out)[0])

    def _shift(self, ps: ParticleSet, ev: Evaluation, dt: float) -> None:
        """Sun et al. 2017 shifting with CFL = C1 and Ma = max|u| / c (see terms.shifting)."""
        cfg = self.scheme.cfg
        umax = self.scheme.comm.allreduce(max_fluid_speed(ps.v, ps.kind), "max")  # Ma of the whole flow
        ma = umax / float(cfg.phases.c.max())
        coeff = cfg.C[0] * ma * self.scheme.radius**2
        cap = cfg.shifting.max_displacement * cfg.dx
        box = cfg.box
        apply_shift(ps.x, ps.v, ps.kind, ev.gradc, ev.gradv, coeff, cap,
                    cfg.shifting.velocity_correction, box.lo, box.length, box.periodic)
