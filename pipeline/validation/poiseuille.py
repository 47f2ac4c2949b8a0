"""2D Poiseuille flow from rest between no-slip plates vs the Morris et al. (1997) series.

u(y, t) = F/(2 nu) y (L - y) - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / L)
          exp(-(2n+1)^2 pi^2 nu t / L^2)       (validation-data 1b)

Error: max over fluid particles of |u_x - u(y)| / u_max at each output time.
"""

from __future__ import annotations

import math

import numpy as np

from solver.io import list_snapshots, read_snapshot

from .plotting import save, plt

DEFAULT_RESOLUTION = 20
RESOLUTIONS = (10, 20, 40)
MAIN_ERROR = "linf_profile_error_steady"
#: validation-data 1b acceptance [S]: steady centreline within 1 % with >= 20 particles
#: across; L-infinity profile error < 2 % at every output time. At 10 across: 5 %, 2.5 %.
TOL = {"steady_centreline": {10: 0.025, 20: 0.01, 40: 0.01},
       "profile": {10: 0.05, 20: 0.02, 40: 0.02}}
#: Morris (1997) output times [s], and the series' reference values of the table in
#: validation-data 1b at y = L/2 (checked in the tests against series()).
TIMES = (0.0225, 0.045, 0.1125, 0.225, 1.0)


def overrides(resolution: int) -> dict:
    dx = 1e-3 / resolution
    return {"dx": dx, "domain": {"lo": [0.0, 0.0], "hi": [10 * dx, 1e-3], "periodic": [True, False]}}


def series(y, t, F=1e-4, nu=1e-6, L=1e-3, terms=200):
    u = F / (2 * nu) * y * (L - y)
    for n in range(terms):
        k = 2 * n + 1
        u = u - 4 * F * L**2 / (nu * math.pi**3 * k**3) * np.sin(k * math.pi * y / L) * \
            math.exp(-(k**2) * math.pi**2 * nu * t / L**2)
    return u


def _params(scene):
    ph = scene.phases[0]
    return scene.physics.gravity[0], ph.mu / ph.rho0, scene.domain.hi[1] - scene.domain.lo[1]


def history(rundir, scene):
    F, nu, L = _params(scene)
    umax = F * L**2 / (8 * nu)
    rows = []
    for snap in list_snapshots(rundir):
        ps, at = read_snapshot(snap, fields=("v", "kind"))
        t = float(at["time"])
        fl = ps.kind == 0
        y = ps.x[fl, 1] - scene.domain.lo[1]
        ex = series(y, t, F, nu, L)
        err = float(np.abs(ps.v[fl, 0] - ex).max() / umax)
        mid = np.abs(y - L / 2) < 0.6 * scene.dx
        rows.append(dict(t=t, err=err, uc=float(ps.v[fl, 0][mid].mean()), uc_ex=float(series(np.array([L / 2]), t, F, nu, L)[0]),
                         y=y, u=ps.v[fl, 0].copy()))
    return rows, umax


def evaluate(rundir, scene) -> dict:
    rows, umax = history(rundir, scene)
    _, _, L = _params(scene)
    res = int(round(L / scene.dx))
    tp, tc = TOL["profile"].get(res, 0.02), TOL["steady_centreline"].get(res, 0.01)
    at_times = {f"{t:g}": min(rows, key=lambda r: abs(r["t"] - t))["err"] for t in TIMES if t <= rows[-1]["t"] + 1e-12}
    last = rows[-1]
    metrics = {"t_end": last["t"], "linf_profile_error_steady": last["err"],
               "linf_profile_error_at": at_times, "max_linf_profile_error": max(at_times.values()),
               "centreline_error_steady": abs(last["uc"] / last["uc_ex"] - 1.0)}
    passed = metrics["max_linf_profile_error"] <= tp and metrics["centreline_error_steady"] <= tc
    return {"metrics": metrics,
            "reference": {"source": "Morris, Fox & Zhu 1997 series solution (validation-data 1b)",
                          "u_max": umax, "times": list(TIMES)},
            "tolerance": {"linf_profile_error": tp, "centreline_error_steady": tc,
                          "why": "validation-data 1b [S]: 1 % steady centreline, 2 % profile at >= 20 across"},
            "passed": passed}


def plot(rundir, scene, result, path) -> None:
    rows, umax = history(rundir, scene)
    F, nu, L = _params(scene)
    fig, ax = plt.subplots(figsize=(6, 4))
    yy = np.linspace(0, L, 200)
    for t in TIMES:
        r = min(rows, key=lambda r: abs(r["t"] - t))
        ax.plot(r["u"] / umax, r["y"] / L, ".", ms=3)
        ax.plot(series(yy, r["t"], F, nu, L) / umax, yy / L, "k-", lw=0.8)
    ax.set_xlabel("u / u_max")
    ax.set_ylabel("y / L")
    ax.set_title(f"Poiseuille start-up, N={result['resolution']} (dots SPH, lines series)")
    save(fig, path)
