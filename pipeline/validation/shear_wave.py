"""3D decaying shear wave u_x = U sin(2 pi z / L): amplitude vs exp(-4 pi^2 nu t / L^2).

The amplitude is the least-squares projection A = sum u_x s / sum s^2, s = sin(2 pi z / L),
over all particles at their current positions.
"""

from __future__ import annotations

import math

import numpy as np

from solver.io import list_snapshots, read_snapshot

from .plotting import series_plot

DEFAULT_RESOLUTION = 20
RESOLUTIONS = (10, 20, 40)
MAIN_ERROR = "amplitude_error"
#: 2 % at N = 20 and above: Morris et al. (1997) reach ~1 % on the related Poiseuille
#: start-up; coarser N = 10 (3 kernel radii per wavelength) gets 5 %.
TOL = {10: 0.05, 20: 0.02, 40: 0.02}


def overrides(resolution: int) -> dict:
    dx = 1.0 / resolution
    return {"dx": dx, "domain": {"lo": [0.0, 0.0, 0.0], "hi": [10 * dx, 10 * dx, 1.0],
                                 "periodic": [True, True, True]}}


def history(rundir, nu, L):
    rows = []
    for snap in list_snapshots(rundir):
        ps, at = read_snapshot(snap, fields=("v",))
        t = float(at["time"])
        s = np.sin(2 * np.pi * ps.x[:, 2] / L)
        amp = float((ps.v[:, 0] * s).sum() / (s * s).sum())
        rows.append(dict(t=t, amp=amp, exact=math.exp(-4 * math.pi**2 * nu * t / L**2),
                         vz_max=float(np.abs(ps.v[:, 1:]).max())))
    return rows


def evaluate(rundir, scene) -> dict:
    ph = scene.phases[0]
    nu, L = ph.mu / ph.rho0, scene.domain.hi[2] - scene.domain.lo[2]
    rows = history(rundir, nu, L)
    a0 = rows[0]["amp"]
    errs = [abs(r["amp"] / (a0 * r["exact"]) - 1.0) for r in rows]
    res = int(round(L / scene.dx))
    tol = TOL.get(res, 0.02)
    metrics = {"t_end": rows[-1]["t"], "amplitude_error": errs[-1], "max_amplitude_error": max(errs),
               "cross_velocity_max": max(r["vz_max"] for r in rows)}
    return {"metrics": metrics,
            "reference": {"source": "exact decay exp(-4 pi^2 nu t / L^2) of a sinusoidal shear wave",
                          "nu": nu, "L": L, "amplitude_ratio_at_t_end": rows[-1]["exact"]},
            "tolerance": {"amplitude_error": tol, "why": "viscous decay within 2 % at >= 20 particles "
                          "per wavelength (5 % at 10), the accuracy of Morris et al. 1997's laminar tests"},
            "passed": errs[-1] <= tol}


def plot(rundir, scene, result, path) -> None:
    ph = scene.phases[0]
    L = scene.domain.hi[2] - scene.domain.lo[2]
    rows = history(rundir, ph.mu / ph.rho0, L)
    t = [r["t"] for r in rows]
    a0 = rows[0]["amp"]
    series_plot(path, f"3D shear wave, N={result['resolution']}", "t [s]", "amplitude / U",
                [(t, [r["amp"] / a0 for r in rows], "airblast", "o-"),
                 (t, [r["exact"] for r in rows], "exact", "k--")])
