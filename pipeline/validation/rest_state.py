"""Periodic rest state: a perfect lattice at rest stays at rest to round-off for 10,000 steps.

Reference: sum_b V_b grad W_ab = 0 on a lattice (validation-data 0.2), so every force
cancels pairwise; only round-off may move particles. Velocities are compared with the
scale of the pair forces, c * eps_machine.
"""

from __future__ import annotations

import numpy as np

from solver.io import list_snapshots, read_snapshot

from .plotting import series_plot

DEFAULT_RESOLUTION = 32
RESOLUTIONS = (32,)
MAIN_ERROR = "max_velocity_over_c"
#: round-off bound: |v| / c below 1e-10 (machine eps 2.2e-16 times the ~1e4 steps and
#: the ~1e2 terms of a sum, with margin); displacement below 1e-10 dx.
V_TOL = 1e-10
X_TOL = 1e-10


def overrides(resolution: int) -> dict:
    return {}


def history(rundir):
    rows = []
    x0 = None
    for snap in list_snapshots(rundir):
        ps, at = read_snapshot(snap)
        order = np.argsort(ps.id)
        x = ps.x[order]
        if x0 is None:
            x0 = x
        rows.append(dict(step=int(at["step"]), t=float(at["time"]),
                         vmax=float(np.abs(ps.v).max()), xmax=float(np.abs(x - x0).max()),
                         rho_spread=float(ps.rho.max() - ps.rho.min())))
    return rows


def evaluate(rundir, scene) -> dict:
    rows = history(rundir)
    c = scene.phases[0].c
    vmax = max(r["vmax"] for r in rows)
    xmax = max(r["xmax"] for r in rows)
    metrics = {"steps": rows[-1]["step"], "max_velocity_over_c": vmax / c,
               "max_displacement_over_dx": xmax / scene.dx,
               "rho_spread_over_rho0": max(r["rho_spread"] for r in rows) / scene.phases[0].rho0}
    passed = metrics["max_velocity_over_c"] <= V_TOL and metrics["max_displacement_over_dx"] <= X_TOL \
        and rows[-1]["step"] >= 10000
    return {"metrics": metrics,
            "reference": {"source": "exact rest: zero velocity, zero displacement (validation-data 0.2)"},
            "tolerance": {"max_velocity_over_c": V_TOL, "max_displacement_over_dx": X_TOL,
                          "steps": 10000, "why": "round-off accumulated over 1e4 steps"},
            "passed": passed}


def plot(rundir, scene, result, path) -> None:
    rows = history(rundir)
    c = scene.phases[0].c
    series_plot(path, "periodic rest state", "step", "max |v| / c",
                [([r["step"] for r in rows], [max(r["vmax"] / c, 1e-300) for r in rows], "airblast", "o-")],
                logy=True)
