"""Oscillating droplet (2D, mode 2): period against Lamb's formula, amplitude decay.

Reference (validation-data 1f; Adami, Hu & Adams 2010 sec. 4.2, PySPH oscillating_rod.py):
omega^2 = n (n^2 - 1) sigma / ((rho_i + rho_o) R^3), n = 2 (2D column); R = 0.2,
sigma = 1: T = 0.3245 (ratio 1), 0.2295 (ratio 1000). The semi-axis is
(max x - min x) / 2 of the drop particles. Acceptance [S]: period from successive
maxima within 5 % at R / dx >= 24, converging on refinement. The same module runs
``oscillating-droplet-1000``.
"""

from __future__ import annotations

import math

import numpy as np

from .multiphase import phase_sums, scaled_tolerance, snapshots
from .plotting import series_plot

DEFAULT_RESOLUTION = 50
RESOLUTIONS = (30, 40, 50)
MAIN_ERROR = "period_error"
RADIUS = 0.2
TOL = {"period": 0.05, "r_over_dx": 24.0}


def overrides(resolution: int) -> dict:
    return {"dx": 1.0 / resolution}


def lamb_period(scene) -> float:
    names = [p.name for p in scene.phases]
    rho_i = scene.phases[names.index("drop")].rho0
    rho_o = scene.phases[names.index("outer")].rho0
    sigma = scene.phases[names.index("drop")].sigma
    omega = math.sqrt(6.0 * sigma / ((rho_i + rho_o) * RADIUS**3))
    return 2 * math.pi / omega


def history(rundir, scene):
    idrop = [p.name for p in scene.phases].index("drop")
    rows = []
    for t, ps in snapshots(rundir, fields=("phase", "kind", "m", "rho", "vol", "v")):
        d = (ps.phase == idrop) & (ps.kind == 0)
        rows.append((t, 0.5 * float(ps.x[d, 0].max() - ps.x[d, 0].min()) + 0.5 * scene.dx,
                     phase_sums(ps, idrop)[1]))
    return rows


#: an extremum whose swing to a neighbouring extremum is below this fraction of the
#: whole swing max(a) - min(a) is noise: the semi-axis is set by the one outermost
#: particle, which jitters by a fraction of dx (at ratio 1000, N = 30, it made a
#: spurious maximum 0.008 after the first one)
MIN_SWING = 0.1


def _extrema(t, a):
    """Indices of the maxima and minima of ``a``, alternating, without noise pairs."""
    ext = [(i, 1) for i in range(1, len(a) - 1) if a[i] >= a[i - 1] and a[i] > a[i + 1]]
    ext += [(i, -1) for i in range(1, len(a) - 1) if a[i] <= a[i - 1] and a[i] < a[i + 1]]
    ext.sort()
    thr = MIN_SWING * (max(a) - min(a))
    while len(ext) > 1:  # drop the adjacent max/min pair with the smallest swing
        sw = [abs(a[p[0]] - a[q[0]]) for p, q in zip(ext, ext[1:])]
        k = min(range(len(sw)), key=sw.__getitem__)
        if sw[k] >= thr:
            break
        del ext[k:k + 2]
    return [i for i, s in ext if s > 0], [i for i, s in ext if s < 0]


def _peak(t, a, i):
    """Parabolic refinement of a sampled extremum (time, value)."""
    y0, y1, y2 = a[i - 1], a[i], a[i + 1]
    den = y0 - 2 * y1 + y2
    s = 0.5 * (y0 - y2) / den if den != 0 else 0.0
    dt = t[i + 1] - t[i]
    return t[i] + s * dt, y1 - 0.25 * (y0 - y2) * s


def evaluate(rundir, scene) -> dict:
    rows = history(rundir, scene)
    t = np.array([r[0] for r in rows])
    a = np.array([r[1] for r in rows])
    mx, mn = _extrema(t, a)
    T_ref = lamb_period(scene)
    peaks = [_peak(t, a, i) for i in mx]
    troughs = [_peak(t, a, i) for i in mn]
    if len(peaks) >= 2:
        T, how = peaks[1][0] - peaks[0][0], "successive maxima"
    elif peaks and troughs and troughs[0][0] > peaks[0][0]:
        T, how = 2 * (troughs[0][0] - peaks[0][0]), "2 x (first minimum - first maximum)"
    else:
        T, how = float("nan"), "no oscillation found"
    amp = [p[1] - RADIUS for p in peaks]
    decay = amp[1] / amp[0] if len(amp) >= 2 and amp[0] != 0 else None
    r_dx = RADIUS / scene.dx
    tol = scaled_tolerance(TOL["period"], r_dx / TOL["r_over_dx"])
    err = abs(T / T_ref - 1.0) if math.isfinite(T) else float("inf")
    metrics = {"t_end": float(t[-1]), "period": T, "period_from": how, "period_error": err,
               "R_over_dx": r_dx, "maxima": peaks, "minima": troughs,
               "amplitude_ratio_successive_maxima": decay,
               "first_amplitude": amp[0] if amp else None,
               "area_error": abs(rows[-1][2] / rows[0][2] - 1.0)}
    return {"metrics": metrics,
            "reference": {"source": "Lamb, 2D mode 2: omega^2 = 6 sigma / ((rho_i + rho_o) R^3) "
                          "(validation-data 1f; Adami 2010)", "period": T_ref},
            "tolerance": {"period_error": tol,
                          "why": "validation-data 1f [S]: 5 % at R/dx >= 24, relaxed as 1st order below"},
            "passed": bool(err <= tol)}


def plot(rundir, scene, result, path) -> None:
    rows = history(rundir, scene)
    t = [r[0] for r in rows]
    T = result["reference"]["period"]
    series_plot(path, f"{result['case']} N={result['resolution']}: T = {result['metrics']['period']:.4f} "
                f"(Lamb {T:.4f})", "t", "semi-axis (max x - min x)/2",
                [(t, [r[1] for r in rows], "airblast", ".-"),
                 (t, [RADIUS] * len(t), "R", "k--")])
