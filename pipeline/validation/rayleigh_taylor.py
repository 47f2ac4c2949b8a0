"""Rayleigh-Taylor instability (2D, Atwood 0.2857): per-phase mass and volume, spike
descent, early growth against linear theory, interface at t = 1, 3, 5.

Reference (validation-data 1g; Cummins & Rudman 1999, Grenier et al. 2009, Adami et al.
2013, PySPH rayleigh_taylor.py): box 1 x 2, no-slip walls, y = 1 - 0.15 sin(2 pi x),
rho 1.8 over 1, g = 1, Re = 420. Published results are figures only: a single heavy
spike falls at x = 0.25 while the light bubble rises at x = 0.75; by t = 3 the spike's
head rolls up into two Kelvin-Helmholtz mushroom lobes, and by t = 5 the spike has
reached y ~ 0.2-0.4 with the lobes wound into secondary vortices (Grenier 2009 Fig. 10,
Cummins & Rudman Fig. 12). The plot shows ours at the same times for that comparison.
Inviscid linear growth sqrt(A g k) = 1.340 (rough: the amplitude 0.15 is not small,
viscosity lowers the rate), from rest A(t) = A0 cosh(n t).
Checks [S]: each phase's mass exact and volume within 1 %; spike tip descending
monotonically for t <= 5. The growth rate is reported, not a pass criterion.
"""

from __future__ import annotations

import math

import numpy as np

from .multiphase import phase_sums, snapshots
from .plotting import plt, save

DEFAULT_RESOLUTION = 25
RESOLUTIONS = (15, 20, 25)
MAIN_ERROR = "volume_error_max"
ATWOOD = (1.8 - 1.0) / (1.8 + 1.0)
VOLUME_TOL = 0.01


def overrides(resolution: int) -> dict:
    return {"dx": 1.0 / resolution}


def history(rundir, scene):
    names = [p.name for p in scene.phases]
    ih, il = names.index("heavy"), names.index("light")
    rows = []
    for t, ps in snapshots(rundir, fields=("phase", "kind", "m", "rho", "vol", "v")):
        fl = ps.kind == 0
        hv, lt = fl & (ps.phase == ih), fl & (ps.phase == il)
        rows.append(dict(t=t, spike=float(ps.x[hv, 1].min()), bubble=float(ps.x[lt, 1].max()),
                         heavy=phase_sums(ps, ih), light=phase_sums(ps, il)))
    return rows


def evaluate(rundir, scene) -> dict:
    rows = history(rundir, scene)
    r0 = rows[0]
    mass_err = max(abs(r[k][0] / r0[k][0] - 1.0) for r in rows for k in ("heavy", "light"))
    vol_err = max(abs(r[k][1] / r0[k][1] - 1.0) for r in rows for k in ("heavy", "light"))
    tip = [(r["t"], r["spike"]) for r in rows if r["t"] <= 5.0 + 1e-9]
    slack = 0.1 * scene.dx
    rises = [b[1] - a[1] for a, b in zip(tip, tip[1:]) if b[1] > a[1] + slack]
    A0 = 0.5 * (r0["bubble"] - r0["spike"])
    g = abs(scene.physics.gravity[1])
    n_lin = math.sqrt(ATWOOD * g * 2 * math.pi)
    early = [(r["t"], 0.5 * (r["bubble"] - r["spike"]) / A0) for r in rows if 0.2 <= r["t"] <= 1.0]
    rates = [math.acosh(max(q, 1.0)) / t for t, q in early]
    n_fit = float(np.mean(rates)) if rates else float("nan")
    at = {f"{T:g}": min(rows, key=lambda r: abs(r["t"] - T))["spike"] for T in (1, 3, 5)
          if rows[-1]["t"] >= T - 1e-9}
    metrics = {"t_end": rows[-1]["t"], "mass_error_max": mass_err, "volume_error_max": vol_err,
               "spike_tip_y_at": at, "spike_monotonic": not rises,
               "spike_rise_max": max(rises) if rises else 0.0,
               "growth_rate_early": n_fit, "growth_rate_linear_inviscid": n_lin,
               "growth_rate_ratio": n_fit / n_lin}
    passed = mass_err < 1e-12 and vol_err <= VOLUME_TOL and not rises
    return {"metrics": metrics,
            "reference": {"source": "Cummins & Rudman 1999 / Grenier 2009 set-up (validation-data 1g); "
                          "interface shapes published as figures only (see module docstring)",
                          "growth_rate_linear_inviscid": n_lin, "atwood": ATWOOD},
            "tolerance": {"mass_error_max": 1e-12, "volume_error_max": VOLUME_TOL,
                          "spike_monotonic_slack": slack,
                          "why": "validation-data 1g cheap test [S]: conservation per phase and a "
                                 "monotonically descending spike for t <= 5"},
            "passed": bool(passed)}


def plot(rundir, scene, result, path) -> None:
    ih = [p.name for p in scene.phases].index("heavy")
    snaps = snapshots(rundir, fields=("phase", "kind"))
    times = [T for T in (0, 1, 3, 5) if snaps[-1][0] >= T - 1e-9]
    fig, axs = plt.subplots(1, len(times), figsize=(2.6 * len(times), 5))
    for ax, T in zip(np.atleast_1d(axs), times):
        t, ps = min(snaps, key=lambda s: abs(s[0] - T))
        fl = ps.kind == 0
        for sel, col in ((fl & (ps.phase != ih), "tab:blue"), (fl & (ps.phase == ih), "tab:red")):
            ax.plot(ps.x[sel, 0], ps.x[sel, 1], ".", ms=2, color=col)
        ax.set_aspect("equal")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 2)
        ax.set_title(f"t = {t:.1f}")
    fig.suptitle(f"Rayleigh-Taylor A = 0.2857, N = {result['resolution']} (red heavy)")
    save(fig, path)
