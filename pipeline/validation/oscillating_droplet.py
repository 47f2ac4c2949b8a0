"""Oscillating droplet (2D, mode 2): period against the linear theory, amplitude decay.

Set-up (validation-data 1f; Adami, Hu & Adams 2010 sec. 4.2, PySPH oscillating_rod.py):
R = 0.2, sigma = 1, nu = 0.05 in both phases (ratio 1), V0 = 10, r0 = 0.05. The
semi-axis is (max x - min x) / 2 of the drop particles; the period is the time between
its successive maxima. The same module runs ``oscillating-droplet-1000``.

Reference. Lamb's formula, omega^2 = n (n^2 - 1) sigma / ((rho_i + rho_o) R^3), n = 2
(2D column), T = 0.3245 (ratio 1), 0.2295 (ratio 1000), is inviscid; these cases are
not. At nu = 0.05 in both phases the linear viscous normal mode (:func:`viscous_mode`,
the 2D counterpart of Miller & Scriven 1968 and Prosperetti 1980, which reduces to
Lamb's formula as nu -> 0) has T = 0.4032, 24 % above Lamb's: the potential flows
inside and outside slide past each other at the interface, and the vortex sheet that
viscosity spreads there (Stokes layers of thickness sqrt(2 nu / omega) = 0.07 = 0.36 R)
lowers the frequency as much as it damps (both n sqrt(nu omega / 2) / (2 R) for small
nu). At ratio 1000 (nu_out = 5e-4, rho_out = 1e-3) the outer phase carries no such
layer: T = 0.2367, 3.1 % above Lamb. ``period_error``, the pass criterion, is against
the viscous mode, with validation-data 1f's tolerance (5 % at R / dx >= 24, relaxed as
first order below); ``period_error_lamb`` against Lamb's inviscid period is reported
beside it. Measured, ratio 1, N = 60 / 90 / 120 (R / dx = 12 / 18 / 24): T = 0.4062 /
0.4083 / 0.40321, +0.75 / +1.27 / +0.01 % against the viscous mode's 0.40317 (+25.2 /
25.8 / 24.3 % against Lamb): the solver converges on the viscous theory, so no SPH error
hides in the 24 %, and Lamb's 5 % cannot be met by a correct solution of this set-up.
The error is not monotonic in N at this ~1 % level; the period of the drop's quadrupole
moment mean(x'^2 - y'^2), which uses every drop particle instead of the outermost one,
gives the same pattern (+0.98 / +2.16 / +0.32 %, ``period_quadrupole``). At R / dx = 6-10
(N = 30-50) the Stokes layer is thinner than the kernel support 3h and T came out 4-7 %
short of the viscous mode. The amplitude ratio of successive maxima (semi-axis - R) is
reported against the mode's exp(-gamma T) = 0.138 (ratio 1; measured 0.141 / 0.155 /
0.145) and 0.383 (ratio 1000).

Ratio 1000, N = 30 / 40 / 50 / 120 (R / dx = 6 / 8 / 10 / 24; 47 / 91 / 152 / 1,581 s on
1 thread): T = 0.2272 / 0.2508 / 0.2569 / 0.2596, -4.0 / +6.0 / +8.5 / +9.7 % against
the viscous mode's 0.2367 (the quadrupole's -2.8 / +3.8 / +5.2 / +7.0 %): within the
relaxed tolerance at R / dx <= 10 (12-20 % there) but not the 5 % at R / dx = 24 (not
passed): the period settles about 10 % above the theory as N grows, and the oscillation
is over-damped (amplitude ratio 0.05 at N = 50, 0.24 at N = 120, against 0.38; at N = 50
the semi-axis oscillates about a mean 0.5 dx below R). Not the cause
(measured at N = 50): the pair viscosity across the interface (the harmonic mean of Hu &
Adams 2006, 2 mu_out, instead of eq 6's 100 mu_out: T = 0.2561, ratio 0.048, the same)
nor the interface pressure (Adami's density-weighted form: one period only, worse).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ive, kve

from .multiphase import pairing, phase_sums, scaled_tolerance, snapshots
from .plotting import series_plot

DEFAULT_RESOLUTION = 120
RESOLUTIONS = (60, 90, 120)
#: ratio 1000: the light phase's c = 632.5 m/s (equal stiffness, see its scene) makes dt
#: ~30 x smaller and the cost grow as N^3 from a 30 x higher start (N = 120: 50,792 steps,
#: 1,581 s on 1 thread); the default is still the acceptance resolution R / dx = 24
CASE_RESOLUTIONS = {"oscillating-droplet-1000": (120, (30, 60, 120))}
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


def _mode_matrix(s, n, R, sigma, rho_i, rho_o, mu_i, mu_o):
    """Boundary conditions at r = R of the mode exp(s t) cos(n theta) (see viscous_mode)
    on the amplitudes (A, B[, C, D]) of phi_i = A (r/R)^n, psi_i = B I_n(k_i r) / I_n(k_i R),
    phi_o = C (R/r)^n, psi_o = D K_n(k_o r) / K_n(k_o R)."""
    ki = np.sqrt(s * rho_i / mu_i)
    zi = ki * R
    ip = (ive(n - 1, zi) + ive(n + 1, zi)) / (2.0 * ive(n, zi))  # I_n' / I_n (scaled)
    ipp = 1.0 + n * n / zi**2 - ip / zi  # I_n'' / I_n (modified Bessel equation)
    # u_r = U cos, u_theta = V sin; U, V, U', V' at R for each amplitude
    ui = np.array([n / R, n / R, 0, 0], complex)
    vi = np.array([-n / R, -ki * ip, 0, 0], complex)
    dui = np.array([n * (n - 1) / R**2, n * (ki * ip / R - 1.0 / R**2), 0, 0], complex)
    dvi = np.array([-n * (n - 1) / R**2, -ki**2 * ipp, 0, 0], complex)
    ti = mu_i * (dvi - vi / R - n * ui / R)  # tau_r theta
    pi_ = np.array([rho_i * s, 0, 0, 0], complex)  # p = -rho s phi
    if rho_o == 0.0 and mu_o == 0.0:  # free surface
        nrm = pi_ + 2 * mu_i * dui + sigma * (n * n - 1) / R**2 * ui / s
        return np.array([ti[:2], nrm[:2]])
    ko = np.sqrt(s * rho_o / mu_o)
    zo = ko * R
    kp = -(kve(n - 1, zo) + kve(n + 1, zo)) / (2.0 * kve(n, zo))  # K_n' / K_n
    kpp = 1.0 + n * n / zo**2 - kp / zo
    uo = np.array([0, 0, -n / R, n / R], complex)
    vo = np.array([0, 0, -n / R, -ko * kp], complex)
    duo = np.array([0, 0, n * (n + 1) / R**2, n * (ko * kp / R - 1.0 / R**2)], complex)
    dvo = np.array([0, 0, n * (n + 1) / R**2, -ko**2 * kpp], complex)
    to = mu_o * (dvo - vo / R - n * uo / R)
    po = np.array([0, 0, rho_o * s, 0], complex)
    nrm = pi_ + 2 * mu_i * dui - po - 2 * mu_o * duo + sigma * (n * n - 1) / R**2 * ui / s
    return np.array([ui - uo, vi - vo, ti - to, nrm])


def viscous_mode(n, R, sigma, rho_i, rho_o, mu_i, mu_o) -> complex:
    """Growth rate s = -gamma + i omega of the small-amplitude mode n of a 2D viscous
    column (radius R, density rho_i, viscosity mu_i) in a viscous outer fluid (rho_o,
    mu_o; rho_o = mu_o = 0: free surface), after the normal-mode analysis of Miller &
    Scriven 1968 (JFM 32:417) and Prosperetti 1980 (J. Mec. 19:149) for the 3D drop,
    written here for the plane circular interface.

    Linearised Navier-Stokes in each phase, u = grad phi + curl(psi e_z) with
    lap phi = 0 (p = -rho s phi) and lap psi = k^2 psi, k^2 = s rho / mu:
    phi ~ r^n, psi ~ I_n(k r) inside, phi ~ r^-n, psi ~ K_n(k r) outside. At r = R
    (interface r = R + zeta cos(n theta) e^(s t), kinematic s zeta = u_r): u_r and
    u_theta continuous, tangential stress continuous, normal stress jump
    (-p + 2 mu du_r/dr)_i - (...)_o = -sigma (n^2 - 1) zeta / R^2. The root of the
    determinant is followed by Newton's method from Lamb's inviscid i omega_0,
    omega_0^2 = n (n^2 - 1) sigma / ((rho_i + rho_o) R^3), as the viscosities grow
    from 1e-5 of theirs. Limits (tests): mu -> 0 gives Lamb; equal fluids at small nu,
    gamma = omega_0 - omega = n sqrt(nu omega_0 / 2) / (2 R) (Stokes layers); a free
    surface at small nu, gamma = 2 n (n - 1) nu / R^2.
    """
    w0 = math.sqrt(n * (n * n - 1) * sigma / ((rho_i + rho_o) * R**3))
    s = complex(0.0, w0)
    for lam in np.geomspace(1e-5, 1.0, 60):
        def f(z):
            return np.linalg.det(_mode_matrix(z, n, R, sigma, rho_i, rho_o, lam * mu_i, lam * mu_o))
        for _ in range(50):
            dz = 1e-7 * abs(s)
            ds = f(s) / ((f(s + dz) - f(s - dz)) / (2 * dz))
            s -= ds
            if abs(ds) < 1e-13 * abs(s):
                break
        else:
            raise RuntimeError(f"viscous_mode: Newton did not converge at {lam:g} x viscosity")
    return complex(s)


def scene_mode(scene) -> complex:
    """:func:`viscous_mode` (n = 2) of the scene's drop and outer phases."""
    names = [p.name for p in scene.phases]
    d, o = scene.phases[names.index("drop")], scene.phases[names.index("outer")]
    return viscous_mode(2, RADIUS, d.sigma, d.rho0, o.rho0, d.mu, o.mu)


def viscous_period(scene) -> float:
    """2 pi / omega of the scene's viscous normal mode."""
    return 2 * math.pi / scene_mode(scene).imag


def history(rundir, scene):
    idrop = [p.name for p in scene.phases].index("drop")
    rows = []
    for t, ps in snapshots(rundir, fields=("phase", "kind", "m", "rho", "vol", "v")):
        last = ps
        d = (ps.phase == idrop) & (ps.kind == 0)
        rel = ps.x[d] - ps.x[d].mean(0)
        rows.append((t, 0.5 * float(ps.x[d, 0].max() - ps.x[d, 0].min()) + 0.5 * scene.dx,
                     phase_sums(ps, idrop)[1], float((rel[:, 0] ** 2 - rel[:, 1] ** 2).mean())))
    return rows, last


def _period(t, a):
    """(period, how, maxima, minima) of a sampled oscillation."""
    mx, mn = _extrema(t, a)
    peaks = [_peak(t, a, i) for i in mx]
    troughs = [_peak(t, a, i) for i in mn]
    if len(peaks) >= 2:
        return peaks[1][0] - peaks[0][0], "successive maxima", peaks, troughs
    if peaks and troughs and troughs[0][0] > peaks[0][0]:
        return 2 * (troughs[0][0] - peaks[0][0]), "2 x (first minimum - first maximum)", peaks, troughs
    return float("nan"), "no oscillation found", peaks, troughs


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
    rows, last = history(rundir, scene)
    t = np.array([r[0] for r in rows])
    a = np.array([r[1] for r in rows])
    q = np.array([r[3] for r in rows])
    T_lamb = lamb_period(scene)
    mode = scene_mode(scene)
    T_ref = 2 * math.pi / mode.imag
    decay_ref = math.exp(mode.real * T_ref)  # amplitude ratio over one period
    T, how, peaks, troughs = _period(t, a)
    T_q = _period(t, q)[0]
    amp = [p[1] - RADIUS for p in peaks]
    decay = amp[1] / amp[0] if len(amp) >= 2 and amp[0] != 0 else None
    r_dx = RADIUS / scene.dx
    tol = scaled_tolerance(TOL["period"], r_dx / TOL["r_over_dx"])
    err = abs(T / T_ref - 1.0) if math.isfinite(T) else float("inf")
    err_lamb = abs(T / T_lamb - 1.0) if math.isfinite(T) else float("inf")
    metrics = {"t_end": float(t[-1]), "period": T, "period_from": how, "period_error": err,
               "period_error_lamb": err_lamb,
               "period_quadrupole": T_q,
               "period_quadrupole_error": abs(T_q / T_ref - 1.0) if math.isfinite(T_q) else float("inf"),
               "R_over_dx": r_dx, "maxima": peaks, "minima": troughs,
               "amplitude_ratio_successive_maxima": decay,
               "amplitude_ratio_error": abs(decay / decay_ref - 1.0) if decay is not None else None,
               "first_amplitude": amp[0] if amp else None,
               "area_error": abs(rows[-1][2] / rows[0][2] - 1.0),
               "pairing_at_end": pairing(last, scene)}
    return {"metrics": metrics,
            "reference": {"source": "linear viscous normal mode, 2D n = 2 (viscous_mode: Miller & "
                          "Scriven 1968, Prosperetti 1980 in 2D; Lamb's formula as nu -> 0); "
                          "period_lamb: Lamb, omega^2 = 6 sigma / ((rho_i + rho_o) R^3) "
                          "(validation-data 1f; Adami 2010)",
                          "period": T_ref, "period_lamb": T_lamb,
                          "amplitude_ratio": decay_ref},
            "tolerance": {"period_error": tol,
                          "why": "validation-data 1f [S]: 5 % at R/dx >= 24, relaxed as 1st order "
                                 "below; against the viscous mode, since nu = 0.05 puts the exact "
                                 "linear period 24 % (ratio 1) / 3 % (ratio 1000) above Lamb's"},
            "passed": bool(err <= tol)}


def plot(rundir, scene, result, path) -> None:
    rows = history(rundir, scene)[0]
    t = [r[0] for r in rows]
    ref = result["reference"]
    series_plot(path, f"{result['case']} N={result['resolution']}: T = {result['metrics']['period']:.4f} "
                f"(viscous mode {ref['period']:.4f}, Lamb {ref['period_lamb']:.4f})", "t",
                "semi-axis (max x - min x)/2",
                [(t, [r[1] for r in rows], "airblast", ".-"),
                 (t, [RADIUS] * len(t), "R", "k--")])
