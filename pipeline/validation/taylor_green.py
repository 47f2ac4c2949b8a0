"""2D Taylor-Green vortex, Re = 100: max-velocity and kinetic-energy decay vs exp(-8 pi^2 t / Re).

Reference (validation-data.md 1a; PySPH examples/taylor_green.py):
u = -U e^{bt} cos(2 pi x) sin(2 pi y), v = U e^{bt} sin(2 pi x) cos(2 pi y), b = -8 pi^2 / Re,
max|u|(t) = U e^{bt}, KE(t) = KE0 e^{2bt}. Error metrics as PySPH defines them (post_process):
linf = |max|v|_SPH - U e^{bt}| / (U e^{bt});  l1 = mean|v - v_exact| / mean|v_exact|.
"""

from __future__ import annotations

import math

import numpy as np

from solver.io import list_snapshots, read_snapshot

from .plotting import series_plot

DEFAULT_RESOLUTION = 100
RESOLUTIONS = (25, 50, 100)
#: the convergence study uses the L1 velocity error: below 1 % the max-velocity error is
#: set by the noise of single particles (measured 1.15, 0.14, 0.45 % at nx = 25, 50, 100)
MAIN_ERROR = "l1_velocity"
RE = 100.0

#: Tolerances. linf at t = 0.5: the issue's target of 1 % at nx = 100 (PySPH's EDAC
#: reaches 0.99 % there, peer-figures.md); coarser grids get the error a first/second
#: order scheme would have at that spacing (x2 per halving). KE: validation-data 1a
#: asks |KE/KE_exact - 1| < 5 % at t = 1 for nx = 50.
LINF_TOL = {25: 0.04, 50: 0.02, 100: 0.01}
KE_TOL = 0.05


def overrides(resolution: int) -> dict:
    return {"dx": 1.0 / resolution}


def exact_velocity(x, t, U=1.0):
    e = math.exp(-8 * math.pi**2 * t / RE)
    u = -U * e * np.cos(2 * np.pi * x[:, 0]) * np.sin(2 * np.pi * x[:, 1])
    v = U * e * np.sin(2 * np.pi * x[:, 0]) * np.cos(2 * np.pi * x[:, 1])
    return np.stack([u, v], 1)


def history(rundir):
    rows = []
    for snap in list_snapshots(rundir):
        ps, at = read_snapshot(snap, fields=("v", "m"))
        t = float(at["time"])
        speed = np.sqrt((ps.v**2).sum(1))
        ex = np.sqrt((exact_velocity(ps.x, t) ** 2).sum(1))
        decay = math.exp(-8 * math.pi**2 * t / RE)
        rows.append(dict(t=t, vmax=float(speed.max()), decay=decay,
                         linf=abs(speed.max() - decay) / decay,
                         l1=float(np.abs(speed - ex).mean() / ex.mean()),
                         ke=float(0.5 * (ps.m * speed**2).sum())))
    return rows


def evaluate(rundir, scene) -> dict:
    rows = history(rundir)
    ke0 = rows[0]["ke"]
    last = rows[-1]
    ke_err = abs(last["ke"] / (ke0 * last["decay"] ** 2) - 1.0)
    fit = [r for r in rows if r["t"] >= 0.1]
    slope = np.polyfit([r["t"] for r in fit], [math.log(r["vmax"]) for r in fit], 1)[0] if len(fit) > 2 else float("nan")
    b = -8 * math.pi**2 / RE
    res = int(round(1.0 / scene.dx))
    tol = LINF_TOL.get(res, 0.01 if res >= 100 else 0.04)
    metrics = {"t_end": last["t"], "linf_max_velocity": last["linf"], "l1_velocity": last["l1"],
               "ke_error": ke_err, "decay_rate": slope, "decay_rate_error": abs(slope / b - 1.0),
               "max_linf_over_run": max(r["linf"] for r in rows)}
    passed = metrics["linf_max_velocity"] <= tol and ke_err <= KE_TOL
    return {"metrics": metrics,
            "reference": {"source": "exact Taylor-Green decay, U e^{-8 pi^2 t/Re}, Re = 100 "
                          "(validation-data 1a; PySPH taylor_green.py)",
                          "max_velocity_at_t_end": last["decay"], "decay_rate_b": b},
            "tolerance": {"linf_max_velocity": tol, "ke_error": KE_TOL,
                          "why": "1 % at nx = 100 is what PySPH's EDAC reaches (peer-figures.md); "
                                 "KE within 5 % is validation-data 1a's acceptance"},
            "passed": passed}


def plot(rundir, scene, result, path) -> None:
    rows = history(rundir)
    t = [r["t"] for r in rows]
    series_plot(path, f"Taylor-Green Re=100, nx={result['resolution']}", "t [s]", "max |v| [m/s]",
                [(t, [r["vmax"] for r in rows], "airblast", "o-"),
                 (t, [r["decay"] for r in rows], "exact U exp(-8 pi^2 t/Re)", "k--")])
