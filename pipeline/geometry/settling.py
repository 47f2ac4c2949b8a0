"""Settling of a packed start under the solver's own equations (`airblast settle`).

The packing (:mod:`pipeline.geometry.packing`) evens the kernel sums with its own
gradient force. The solver sees more: the background pressure times the packing's
zero-order residual sum_b V_b grad W_ab in eq 5a, and the walls' pressure extrapolated
from the fluid (eq 27). From the packed start these drive a drift of about 1e-2 c in the
first 100 steps of a run at rest (docs/packing.md, "Quiescent restart").

This stage runs the scene's solver on the packed particles with every inlet at rest and
surface tension off (:func:`quiescent_overrides`), and damps the fluid's velocity after
each step, u <- f u: the relaxation of Colagrossi et al. (2012, CPC 183:1641, sec. 3),
du/dt = -(p0 / rho0) sum_b V_b grad W_ab - beta u, here with the full momentum equation
(eqs 4-5, walls, viscosity) and beta = (1 - f) / dt. The scheme's time stays 0, so
ramped inlets and gravity stay at their start. The settled file is the run's end state in
the packed file's layout: the fluid and the outlet's buffers (which the solver convects
with the fluid) take their settled positions; fluid that went through an outlet is
written as a buffer of that patch (its group and normal), and a particle gone by the end
(an outlet buffer deleted beyond R, fluid excluded) is left out, its id never reused.
Ids, masses, walls and markers stay those of the packed file. Without the buffers'
moves a restart from the file is worse than the packed start (docs/packing.md,
"Settling under the solver's equations"); putting the gone buffers back at their packed
positions, where the fluid that went out now sits, made the tiny nozzle after 6000 steps
(351 fluid particles out) start with |rho / rho0 - 1| = 0.56 beside its outlet.

What it cannot remove: at the gas's background pressure the cubic lattice is a saddle of
these dynamics (benchmarks/lattice_stability.py), so the lattice interior, once the
packed band's waves reach it, slides off the lattice and keeps drifting (1.6e-3 c in a
periodic box after 3000 damped steps, 4.5e-3 c in the tiny nozzle after 1000)
(docs/packing.md, "Why the settling keeps a drift").

Under ``mpiexec -n N`` the particles are decomposed over the ranks as in ``airblast solve``
(solver.parallel: slabs, migration each step, rebalancing every ``sort_every`` steps); the
history's figures are reduced over the ranks and rank 0 gathers the end state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: inlet bulk velocity at rest: the scene refuses a zero flow rate (3e-9 c)
U_REST = 1e-6


def quiescent_overrides(scene_path: Path, particles: Path, p_back: float | None = None) -> dict:
    """Scene overrides of a run at rest from ``particles``: every inlet at U_REST without
    swirl, surface tension off (a liquid sheet's start is no capillary equilibrium).
    ``p_back``: every phase's background pressure and the outlets' pressure set to it
    (the scene's own when None)."""
    from ..scene import load_scene
    scene = load_scene(scene_path)
    bounds = [b.model_dump(exclude_none=True) for b in scene.boundaries]
    for b in bounds:
        if b["type"] == "inlet":
            b["velocity"].update(U=U_REST, swirl=0.0)
        elif b["type"] == "outlet" and p_back is not None:
            b["pressure"] = p_back
    over = {"boundaries": bounds, "physics": {"surface_tension": False},
            "initial": {"fill": "file", "path": str(Path(particles).resolve())}}
    if p_back is not None:
        over["phases"] = [dict(ph.model_dump(exclude_none=True), p_back=p_back) for ph in scene.phases]
    return over


@dataclass
class SettleReport:
    steps: int
    factor: float
    wall_s: float
    #: every ``every`` steps: per phase max and RMS of |u| / c, of |a| h / c^2 and of the
    #: summation density's |rho / rho0 - 1| (the kernel-sum spread, walls included in the sums)
    history: list = field(default_factory=list)
    #: fluid displacement from the packed start, in dx (max, RMS)
    displacement_dx: tuple = (0.0, 0.0)
    #: particles of the start gone by the end (outlet buffers deleted, fluid excluded):
    #: left out of the settled file
    not_settled: int = 0
    #: fluid of the start that is no longer fluid (went into an outlet buffer): written as
    #: that outlet's buffers
    changed_kind: int = 0


@dataclass
class SettledState:
    """The particles of the start still there at the end: ids, positions, kinds and
    patch groups (an outlet's group for fluid that became its buffer)."""

    id: np.ndarray
    x: np.ndarray
    kind: np.ndarray
    group: np.ndarray


class SettleDiverged(RuntimeError):
    pass


def _phase_stats(ps, scene, h: float, comm) -> dict:
    """Per phase max and RMS over all ranks' fluid of |u| / c, |a| h / c^2, |rho / rho0 - 1|."""
    from solver.particles import Kind
    out = {}
    fluid = ps.kind == Kind.FLUID
    for k, ph in enumerate(scene.phases):
        sel = fluid & (ps.phase == k)
        q = (np.linalg.norm(ps.v[sel], axis=1) / ph.c, np.linalg.norm(ps.extra["a"][sel], axis=1) * h / ph.c**2,
             np.abs(ps.rho[sel] / ph.rho0 - 1.0))
        n = comm.allreduce(int(sel.sum()), "sum")
        if not n:
            continue
        mx = comm.allreduce(np.array([v.max(initial=0.0) for v in q]), "max")
        rms = np.sqrt(comm.allreduce(np.array([(v**2).sum() for v in q]), "sum") / n)
        out[ph.name] = {"u_max_over_c": float(mx[0]), "u_rms_over_c": float(rms[0]),
                        "a_max_h_over_c2": float(mx[1]), "a_rms_h_over_c2": float(rms[1]),
                        "rho_dev_max": float(mx[2]), "rho_dev_rms": float(rms[2])}
    return out


def settle(scene_path, particles, *, steps: int, factor: float = 0.98, every: int = 50,
           log=None) -> tuple[SettledState | None, SettleReport]:
    """Damped run of ``steps`` steps from the packed file ``particles``; returns the end
    state of the particles of the start still there (None on ranks other than 0 under
    mpiexec) and the report (on every rank)."""
    from solver.parallel.domain import Domain
    from solver.integrator import PredictorCorrector
    from solver.particles import Kind, match_by_id
    from solver.run import _health, _sort

    from ..scene import load_scene
    from ..solve import prepare, solver_config
    scene_path = Path(scene_path)
    scene = load_scene(scene_path, quiescent_overrides(scene_path, Path(particles)))
    scene, ps, patches = prepare(scene, scene_path)
    cfg = solver_config(scene, patches)
    dom = Domain(cfg)
    t0 = time.perf_counter()
    scheme = dom.make_scheme()
    integ = PredictorCorrector(scheme)
    id0, kind0, x0 = ps.id.copy(), ps.kind.copy(), ps.x.copy()
    ps = dom.distribute(ps, scheme)
    scheme.time = 0.0
    _sort(ps, scheme)
    ev = integ.start(ps)
    dt, _ = scheme.dt(ev)
    rep = SettleReport(steps=steps, factor=factor, wall_s=0.0)
    rep.history.append({"step": 0, **_phase_stats(ps, scene, cfg.h, dom.comm)})
    for k in range(1, steps + 1):
        dom.migrate(ps, rebalance=k % cfg.sort_every == 0)
        if k % cfg.sort_every == 0:
            _sort(ps, scheme)
        ev = integ.step(ps, dt)
        bad = dom.first_message(_health(ps, cfg.phases.rho0))
        if bad is not None:
            raise SettleDiverged(f"{particles}: settling step {k}: {bad}; lower --factor "
                                 "or check the packed file (airblast pack's report)")
        if k % every == 0 or k == steps:
            rep.history.append({"step": k, **_phase_stats(ps, scene, cfg.h, dom.comm)})
            if log is not None and dom.is_root:
                g = rep.history[-1]
                log(f"step {k}: " + ", ".join(f"{n} |u| max {s['u_max_over_c']:.2e} c, |a| RMS "
                                               f"{s['a_rms_h_over_c2']:.2e} c^2/h, |rho/rho0 - 1| max "
                                               f"{s['rho_dev_max']:.2e}" for n, s in g.items() if n != "step"))
        ps.v[ps.kind == Kind.FLUID] *= factor  # Colagrossi 2012's -beta u, beta = (1 - f) / dt
        dt, _ = scheme.dt(ev)
    ps = dom.gather(ps)
    rep.wall_s = time.perf_counter() - t0
    if ps is None:
        return None, rep
    # every particle of the start still there takes its settled position (the outlet's
    # buffers move with the fluid they were extrapolated from) and its kind now; particles
    # the run made (an inlet's recycled buffers: none at rest) are not in the packed file
    i0, i1 = match_by_id(id0, ps.id)
    group = ps.extra["group"][i1].copy()
    out = (kind0[i0] == Kind.FLUID) & (ps.kind[i1] == Kind.BUFFER)
    if out.any():  # the solver's patch index -> the file's group, by the patch's markers
        patch = ps.extra["patch"]
        of_patch = {int(ip): int(ps.extra["group"][np.flatnonzero((ps.kind == Kind.MARKER) & (patch == ip))[0]])
                    for ip in np.unique(patch[i1[out]])}
        group[out] = [of_patch[int(ip)] for ip in patch[i1[out]]]
    still = (kind0[i0] == Kind.FLUID) & (ps.kind[i1] == Kind.FLUID)
    moved = np.linalg.norm(ps.x[i1[still]] - x0[i0[still]], axis=1) / cfg.dx
    rep.displacement_dx = (float(moved.max()), float(np.sqrt((moved**2).mean()))) if moved.size else (0.0, 0.0)
    rep.not_settled = id0.size - i0.size  # deleted (outlet buffers beyond R) or excluded
    rep.changed_kind = int(out.sum())
    return SettledState(ps.id[i1], ps.x[i1], ps.kind[i1].copy(), group), rep
