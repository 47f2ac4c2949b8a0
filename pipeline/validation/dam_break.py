"""2D dam break: surge-front position Z(T) against Martin & Moyce (1952), n^2 = 2.

T = t sqrt(2 g / a), Z = max x of the fluid (PySPH's definition). Data digitised in
PySPH examples/db_exp_data.py (validation-data 1d). The experiments lag inviscid
models (gate removal, bottom friction): compare as a band in T (validation-data 1d
[U]: SPH fronts lead by 5-10 %), and check the late slope dZ/dT <= 2 (the Ritter
shallow-water bound: a faster front is a bug).
"""

from __future__ import annotations

import math

import numpy as np

from solver.io import list_snapshots, read_snapshot

from .plotting import series_plot

DEFAULT_RESOLUTION = 25
RESOLUTIONS = (12, 25, 50)
MAIN_ERROR = "max_time_lead"
#: Martin & Moyce 1952, n^2 = 2, a = 2.25 in (T, Z/a), up to Z/a = 4 (the tank wall)
MM_T = np.array([0.832, 1.219, 1.997, 2.547])
MM_Z = np.array([1.217, 1.474, 2.292, 2.995])
#: and the a = 1.125 in series
MM2_T = np.array([0.849, 1.212, 1.602, 2.283, 2.950])
MM2_Z = np.array([1.245, 1.443, 1.884, 2.689, 3.728])
BAND = 0.15  # |T_sph / T_exp - 1| at equal Z: the 5-10 % lead of validation-data 1d, + margin
SLOPE_MAX = 2.0


def overrides(resolution: int) -> dict:
    return {"dx": 1.0 / resolution}


def front(rundir, scene):
    a = scene.initial.fluid_box.hi[0] - scene.initial.fluid_box.lo[0]
    g = abs(scene.physics.gravity[1])
    T, Z = [], []
    for snap in list_snapshots(rundir):
        ps, at = read_snapshot(snap, fields=("kind",))
        fl = ps.kind == 0
        T.append(float(at["time"]) * math.sqrt(2 * g / a))
        Z.append(float(ps.x[fl, 0].max()) / a)
    return np.array(T), np.array(Z)


def evaluate(rundir, scene) -> dict:
    T, Z = front(rundir, scene)
    Zmono = np.maximum.accumulate(Z)
    leads = {}
    for name, te, ze in (("mm_2.25in", MM_T, MM_Z), ("mm_1.125in", MM2_T, MM2_Z)):
        ok = ze < Zmono.max()
        t_sph = np.interp(ze[ok], Zmono, T)  # SPH time to reach each measured Z
        leads[name] = (t_sph / te[ok] - 1.0).tolist()
    allv = [v for vs in leads.values() for v in vs]
    late = (T > 1.5) & (Z < 3.9)
    slope = float(np.polyfit(T[late], Z[late], 1)[0]) if late.sum() > 2 else float("nan")
    metrics = {"max_time_lead": float(max(abs(v) for v in allv)), "time_lead_per_point": leads,
               "mean_time_lead": float(np.mean(allv)), "late_front_slope": slope}
    passed = metrics["max_time_lead"] <= BAND and slope <= SLOPE_MAX
    return {"metrics": metrics,
            "reference": {"source": "Martin & Moyce 1952, n^2 = 2 (validation-data 1d, PySPH db_exp_data.py)",
                          "T": [MM_T.tolist(), MM2_T.tolist()], "Z": [MM_Z.tolist(), MM2_Z.tolist()]},
            "tolerance": {"max_time_lead": BAND, "late_front_slope": SLOPE_MAX,
                          "why": "SPH fronts lead the experiments by 5-10 % in T (gate, friction); "
                                 "a slope above the Ritter bound 2 would be a bug"},
            "passed": passed}


def plot(rundir, scene, result, path) -> None:
    T, Z = front(rundir, scene)
    series_plot(path, f"dam break, {result['resolution']} particles per column width", "T = t sqrt(2g/a)",
                "Z / a", [(T, Z, "airblast", "-"), (MM_T, MM_Z, "Martin & Moyce a=2.25in", "ks"),
                          (MM2_T, MM2_Z, "Martin & Moyce a=1.125in", "k^")])
