"""3D swirling pipe flow: swirl number (eq 12, standard form) measured in a section
downstream of the inlet against the imposed value."""

from __future__ import annotations

import numpy as np

from solver.boundaries.profiles import swirl_number
from solver.io import list_snapshots, read_snapshot

from .plotting import series_plot

DEFAULT_RESOLUTION = 6
RESOLUTIONS = (4, 6, 8)
MAIN_ERROR = "swirl_error"
#: 10 %: the swirl decays by wall friction between inlet and section; at Re_D = 400 over
#: one radius that decay is a few percent (laminar swirl decay ~ exp(-z / (0.1 Re R))),
#: the rest is the coarse section average.
TOL = 0.10


def overrides(resolution: int) -> dict:
    dx = 1.0 / resolution
    return {"dx": dx, "domain": {"lo": [-1.5, -1.5, 0.0], "hi": [1.5, 1.5, 4.0],
                                 "periodic": [False, False, False]}}


def section_swirl(ps, z0, dx, R):
    """Eq 12 over the fluid particles within dx of the section z = z0, weights V."""
    fl = ps.kind == 0
    sel = fl & (np.abs(ps.x[:, 2] - z0) < dx)
    x = ps.x[sel]
    r = np.hypot(x[:, 0], x[:, 1])
    ut = (x[:, 0] * ps.v[sel, 1] - x[:, 1] * ps.v[sel, 0]) / np.maximum(r, 1e-12)
    return swirl_number(r, ut, ps.v[sel, 2], R, weights=ps.vol[sel], rho=ps.rho[sel])


def history(rundir, scene):
    R = scene.initial.pipe.radius
    rows = []
    for snap in list_snapshots(rundir)[1:]:
        ps, at = read_snapshot(snap)
        rows.append((float(at["time"]), section_swirl(ps, 1.0 * R, scene.dx, R)))
    return rows


def evaluate(rundir, scene) -> dict:
    rows = history(rundir, scene)
    S_imp = scene.boundaries[0].velocity.swirl
    t_end = rows[-1][0]
    L, U = scene.domain.hi[2] - scene.domain.lo[2], scene.boundaries[0].velocity.U
    late = [s for t, s in rows if t >= t_end - L / U]
    S = float(np.mean(late))
    err = abs(S / S_imp - 1.0)
    return {"metrics": {"swirl_measured": S, "swirl_imposed": S_imp, "swirl_error": err,
                        "section_z_over_R": 1.0, "swirl_series": rows},
            "reference": {"source": "the imposed inlet swirl number, eq 12 (standard form)", "S_w": S_imp},
            "tolerance": {"swirl_error": TOL, "why": "a few % friction decay over 1 R + coarse section"},
            "passed": err <= TOL}


def plot(rundir, scene, result, path) -> None:
    rows = history(rundir, scene)
    S = scene.boundaries[0].velocity.swirl
    series_plot(path, "swirl number 1 R downstream", "t [s]", "S_w",
                [([t for t, _ in rows], [s for _, s in rows], "measured", "o-"),
                 ([rows[0][0], rows[-1][0]], [S, S], "imposed", "k--")])
