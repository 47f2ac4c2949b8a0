"""3D swirling annular pipe flow: the swirl number (eq 12, standard form) measured in
sections downstream of the inlet against the swirl the imposed inlet profile keeps after
viscous decay.

Reference: steady axisymmetric laminar flow with the fully developed annular Poiseuille
axial profile u_z(r) and no radial velocity. The theta-momentum equation for the angular
momentum Gamma = r u_theta then reads (the theta component of the Navier-Stokes equations
in cylindrical coordinates, Batchelor 1967 appendix 2, with axial diffusion dropped: the
Peclet number U (R - R_in) / nu is 120 here)

    u_z(r) dGamma/dz = nu (d2Gamma/dr2 - (1/r) dGamma/dr),   Gamma(R_in) = Gamma(R) = 0,

a parabolic problem marched in z from the imposed inlet swirl (implicit Euler, 1-D
central differences), and S_w(z) follows from the left-hand integral of eq 12. It leaves
out the swirl's centrifugal coupling back on u_z (order S_w^2) and axial diffusion.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded

from solver.boundaries.profiles import axial_profile, swirl_number
from solver.io import list_snapshots, read_snapshot

from ..permeable import inlet_swirl
from .plotting import series_plot

DEFAULT_RESOLUTION = 8
RESOLUTIONS = (6, 8, 10)
MAIN_ERROR = "swirl_error"
#: sections z / R downstream of the inlet where S_w is compared with the reference
SECTIONS = (0.5, 1.0, 2.0)
#: 10 % of the reference swirl: the reference drops the O(S_w^2) secondary flow, and a
#: 4.8- to 6-particle gap resolves the swirl's boundary layers (0.1 gap) by no particle.
#: Measured (errors at 0.5 / 1 / 2 R): N = 6 5.2 / 7.8 / 14 % (fails), N = 8 4.3 / 5.5 /
#: 1.2 %, N = 10 0.07 / 0.14 / 5.3 %.
TOL = 0.10


def overrides(resolution: int) -> dict:
    dx = 1.0 / resolution
    return {"dx": dx, "domain": {"lo": [-1.5, -1.5, 0.0], "hi": [1.5, 1.5, 4.0],
                                 "periodic": [False, False, False]}}


def reference_swirl(inlet, nu: float, z, n: int = 801, dz: float = 1e-3) -> np.ndarray:
    """S_w(z) of the marched angular-momentum equation (module docstring) for the inlet
    patch ``inlet`` (its imposed swirl; its axial profile, a steady solution only when
    laminar) and kinematic viscosity nu; z: increasing distances downstream [m]."""
    r = np.linspace(inlet.r_in, inlet.r_out, n)
    uz = axial_profile(r, inlet.r_in, inlet.r_out, inlet.velocity.profile, inlet.velocity.U)
    gammas = march_angular_momentum(r, uz, r * inlet_swirl(inlet, r), nu, z, dz)
    return np.array([swirl_number(r, g / r, uz, inlet.r_out) for g in gammas])


def march_angular_momentum(r, uz, gamma0, nu: float, z, dz: float) -> list[np.ndarray]:
    """Gamma(r) at the distances z of u_z dGamma/dz = nu (Gamma'' - Gamma'/r), Gamma = 0 at
    both walls, from Gamma0 at z = 0: implicit Euler in z, central differences on the
    uniform grid r (u_z > 0 inside)."""
    h = r[1] - r[0]
    ri, ui = r[1:-1], uz[1:-1]
    lower = nu / h**2 + nu / (2 * h * ri)  # coefficient of Gamma_{i-1}
    upper = nu / h**2 - nu / (2 * h * ri)  # of Gamma_{i+1}
    ab = np.zeros((3, len(ri)))
    ab[0, 1:] = -dz * upper[:-1] / ui[:-1]
    ab[1] = 1.0 + dz * 2 * nu / h**2 / ui
    ab[2, :-1] = -dz * lower[1:] / ui[1:]
    g, at, out = np.asarray(gamma0, float)[1:-1].copy(), 0.0, []
    for zk in np.atleast_1d(z):
        for _ in range(int(round((zk - at) / dz))):
            g = solve_banded((1, 1), ab, g)
        at = zk
        out.append(np.concatenate([[0.0], g, [0.0]]))
    return out


def section_swirl(ps, z0, dx, R):
    """Eq 12 over the fluid particles within dx of the section z = z0, weights V."""
    fl = ps.kind == 0
    sel = fl & (np.abs(ps.x[:, 2] - z0) < dx)
    x = ps.x[sel]
    r = np.hypot(x[:, 0], x[:, 1])
    ut = (x[:, 0] * ps.v[sel, 1] - x[:, 1] * ps.v[sel, 0]) / np.maximum(r, 1e-12)
    return swirl_number(r, ut, ps.v[sel, 2], R, weights=ps.vol[sel], rho=ps.rho[sel])


def history(rundir, scene):
    """(time, S_w at each of SECTIONS) per snapshot after the first."""
    R = scene.initial.pipe.radius
    rows = []
    for snap in list_snapshots(rundir)[1:]:
        ps, at = read_snapshot(snap)
        rows.append((float(at["time"]), [section_swirl(ps, s * R, scene.dx, R) for s in SECTIONS]))
    return rows


def evaluate(rundir, scene) -> dict:
    rows = history(rundir, scene)
    inlet = scene.boundaries[0]
    S_imp, R = inlet.velocity.swirl, scene.initial.pipe.radius
    ph = scene.phases[0]
    ref = reference_swirl(inlet, ph.mu / ph.rho0, [s * R for s in SECTIONS])
    t_end = rows[-1][0]
    L, U = scene.domain.hi[2] - scene.domain.lo[2], inlet.velocity.U
    late = np.array([s for t, s in rows if t >= t_end - L / U])  # the last flow-through
    S = late.mean(axis=0)
    errs = np.abs(S / ref - 1.0)
    k1 = SECTIONS.index(1.0)
    return {"metrics": {"swirl_error": float(errs[k1]), "swirl_errors": errs.tolist(),
                        "sections_z_over_R": list(SECTIONS), "swirl_measured": S.tolist(),
                        "swirl_reference": ref.tolist(), "swirl_imposed": S_imp,
                        "swirl_kept_measured": float(S[k1] / S_imp),
                        "swirl_kept_reference": float(ref[k1] / S_imp),
                        "swirl_series": rows},
            "reference": {"source": "steady laminar swirl decay in the annulus: angular-momentum "
                          "equation on the annular Poiseuille profile, marched from the imposed "
                          "inlet swirl (eq 12 standard form); module docstring",
                          "S_w_imposed": S_imp, "S_w": ref.tolist()},
            "tolerance": {"swirl_error": TOL, "why": "reference drops the O(S_w^2) secondary flow; "
                          "the swirl boundary layers are under one particle"},
            "passed": bool(np.all(errs <= TOL))}


def plot(rundir, scene, result, path) -> None:
    m = result["metrics"]
    inlet = scene.boundaries[0]
    R = scene.initial.pipe.radius
    ph = scene.phases[0]
    z = np.linspace(0.0, scene.domain.hi[2] - scene.domain.lo[2], 41)
    series_plot(path, "swirl number downstream of the inlet", "z / R", "S_w",
                [(list(z / R), list(reference_swirl(inlet, ph.mu / ph.rho0, z)), "reference (laminar decay)", "k-"),
                 (m["sections_z_over_R"], m["swirl_measured"], "airblast", "o"),
                 ([0.0], [m["swirl_imposed"]], "imposed", "ks")])
