"""Liquid sheet sheared by a 100 m/s gas stream (paper materials, ratio 93): robustness.

The paper's hard regime (section 5: rho_l / rho_g = 1233 / 13.2, mu_l = 0.2 Pa s,
sigma = 0.0636 N/m, c = 340 m/s both, gamma 7 / 1) in a periodic box: a 0.4 mm sheet at
rest between gas layers at 100 m/s. No analytic reference; checks [S] of the issue:
the run completes without NaN or blow-up (solver.run's health checks stop it
otherwise), total and per-phase mass conserved exactly (fixed masses, no particle
leaves), kinetic energy bounded (no source of energy: max KE(t) / KE(0) <= 1.05),
the largest density error max |rho / rho0 - 1| reported.
"""

from __future__ import annotations

import numpy as np

from .multiphase import phase_sums, snapshots
from .plotting import plt, save

DEFAULT_RESOLUTION = 20
RESOLUTIONS = (20, 30, 40)
MAIN_ERROR = "max_density_error"
KE_TOL = 1.05


def overrides(resolution: int) -> dict:
    return {"dx": 2.0e-3 / resolution}


def history(scene, rundir):
    rho0 = np.array([p.rho0 for p in scene.phases])
    rows = []
    for t, ps in snapshots(rundir):
        fl = ps.kind == 0
        rows.append(dict(t=t, ke=float(0.5 * (ps.m[fl] * (ps.v[fl] ** 2).sum(1)).sum()),
                         mass=float(ps.m[fl].sum()), n=int(fl.sum()),
                         drho=float(np.abs(ps.rho[fl] / rho0[ps.phase[fl]] - 1).max()),
                         finite=bool(np.isfinite(ps.v).all() and np.isfinite(ps.rho).all()),
                         phases=[phase_sums(ps, k)[0] for k in range(len(rho0))]))
    return rows


def evaluate(rundir, scene) -> dict:
    rows = history(scene, rundir)
    m0 = rows[0]["mass"]
    mass_err = max(abs(r["mass"] / m0 - 1.0) for r in rows)
    phase_err = max(abs(a / b - 1.0) for r in rows for a, b in zip(r["phases"], rows[0]["phases"]))
    ke_ratio = max(r["ke"] for r in rows) / rows[0]["ke"]
    metrics = {"t_end": rows[-1]["t"], "finite": all(r["finite"] for r in rows),
               "max_density_error": max(r["drho"] for r in rows),
               "mass_error": mass_err, "phase_mass_error": phase_err,
               "ke_max_over_initial": ke_ratio, "ke_end_over_initial": rows[-1]["ke"] / rows[0]["ke"]}
    passed = metrics["finite"] and mass_err < 1e-12 and phase_err < 1e-12 and ke_ratio <= KE_TOL
    return {"metrics": metrics,
            "reference": {"source": "robustness case of the issue (no analytic reference); paper "
                          "section 5 materials"},
            "tolerance": {"mass_error": 1e-12, "ke_max_over_initial": KE_TOL,
                          "why": "exact mass by fixed particle masses; no energy source in a "
                                 "periodic box (5 % margin for elastic/kinetic exchange)"},
            "passed": bool(passed)}


def plot(rundir, scene, result, path) -> None:
    il = [p.name for p in scene.phases].index("liquid")
    t, ps = snapshots(rundir)[-1]
    fig, ax = plt.subplots(figsize=(5, 5))
    fl = ps.kind == 0
    sc = ax.scatter(ps.x[fl, 0] * 1e3, ps.x[fl, 1] * 1e3, c=np.sqrt((ps.v[fl] ** 2).sum(1)), s=4)
    li = fl & (ps.phase == il)
    ax.plot(ps.x[li, 0] * 1e3, ps.x[li, 1] * 1e3, "k.", ms=1.5)
    fig.colorbar(sc, label="|u| [m/s]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_title(f"liquid sheet N={result['resolution']}, t = {t:.2e} s (black: liquid)")
    save(fig, path)
