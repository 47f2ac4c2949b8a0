"""Square droplet relaxing to a circle (2D): Laplace jump, shape, parasitic currents.

Reference (validation-data 1e; PySPH surface_tension/square_droplet.py; Morris 2000,
Adami, Hu & Adams 2010): side s = 0.3 relaxes to R_eq = s / sqrt(pi) (area conserved),
Delta p = sigma / R_eq = 5.908 (2D). Acceptance [S]: jump within 5 % at R / dx >= 13
(inside mean minus outside mean, excluding +-2h around the interface); area conserved
to 1 %; parasitic |u|max mu / sigma < 1e-3 after 10 capillary times sqrt(rho R^3 / sigma).

The jump is compared with Laplace's law for the drop as it is at the end, sigma / R
with R = sqrt(A / pi) from the drop's area A = sum_a V_a: in the weakly compressible
model the drop is compressed by the jump itself (Delta rho / rho = Delta p / (rho c^2):
0.66 % in area at the scene's c = 30, 1.5 % at c = 20; ``area_error`` measures it), so
its radius is 0.3 % below R_eq. ``laplace_error_R_eq`` keeps the comparison with sigma / R_eq.
The same module runs ``square-droplet-1000`` (density and viscosity ratio 1000).

Parasitic capillary number: max over the fluid particles of |u_a| mu_a / sigma, each
particle with its own phase's viscosity, the ratio of the viscous stress the spurious
flow carries to the capillary stress. At ratio 1 it is |u|max mu / sigma. At ratio 1000
the light phase can move faster (N = 80, t = 0.7: 7 x the drop's |u|max) but carries
1000 x less viscous stress per unit speed; ``capillary_number_parasitic_drop_mu``
(|u|max of all particles times the drop's mu) and ``max_velocity_by_phase`` are
reported beside it.

Measured, ratio 1000 (Adami's density-weighted interface pressure, c = 30 / 948.7; 1
thread, 246 / 533 / 1401 s), N = 40 / 60 / 80 (R / dx = 6.8 / 10.2 / 13.5): Laplace
error 9.4 / 4.7 / 3.2 %, area -0.65 / -0.63 / -0.62 %, parasitic Ca 2.8e-3 / 7.4e-4 /
7.2e-4 (drop |u|max 0.014 / 3.7e-3 / 3.6e-3; outer 0.26 / 0.015 / 0.029, i.e. 0.051 /
3.0e-3 / 5.8e-3 with the drop's mu): N = 60 and 80 pass, N = 40 fails on Ca. The jump
error falls at order ~1.6, and is larger than at ratio 1; a likely reading (not tested):
the density-weighted colour puts the force on the drop's rows of the band only, which
lie inside R (kappa ~ 1 / (R - delta)), while at ratio 1 the two sides' errors cancel.
"""

from __future__ import annotations

import math

import numpy as np

from .multiphase import pairing, phase_sums, scaled_tolerance, snapshots
from .plotting import plt, save

DEFAULT_RESOLUTION = 80
RESOLUTIONS = (40, 60, 80)
MAIN_ERROR = "laplace_error"
SIDE = 0.3
TOL = {"laplace": 0.05, "area": 0.01, "capillary_number": 1e-3, "r_over_dx": 13.0}


def overrides(resolution: int) -> dict:
    return {"dx": 1.0 / resolution}


def _drop(scene) -> tuple[int, float, float, float]:
    i = [p.name for p in scene.phases].index("drop")
    ph = scene.phases[i]
    return i, ph.sigma, ph.mu, ph.rho0


def shape(ps, idrop, dx, nbins=32):
    """Centre, and the radius of the outermost drop particle in each angular bin."""
    d = (ps.phase == idrop) & (ps.kind == 0)
    xc = ps.x[d].mean(0)
    rel = ps.x[d] - xc
    r = np.sqrt((rel**2).sum(1))
    th = np.arctan2(rel[:, 1], rel[:, 0])
    b = np.minimum(((th + np.pi) / (2 * np.pi) * nbins).astype(int), nbins - 1)
    rmax = np.array([r[b == k].max() + 0.5 * dx if np.any(b == k) else np.nan for k in range(nbins)])
    return xc, rmax


def evaluate(rundir, scene) -> dict:
    snaps = snapshots(rundir)
    idrop, sigma, mu, rho = _drop(scene)
    R = SIDE / math.sqrt(math.pi)
    dp_ref = sigma / R
    t0, ps0 = snaps[0]
    t, ps = snaps[-1]
    fl = ps.kind == 0
    xc, rmax = shape(ps, idrop, scene.dx)
    r = np.sqrt(((ps.x - xc) ** 2).sum(1))
    h = scene.h
    a0 = phase_sums(ps0, idrop)[1]
    a1 = phase_sums(ps, idrop)[1]
    R_end = math.sqrt(a1 / math.pi)  # the compressed drop's radius (module docstring)
    pin = ps.p[fl & (r < R_end - 2 * h)].mean()
    pout = ps.p[fl & (r > R_end + 2 * h)].mean()
    dp = float(pin - pout)
    speed = np.sqrt((ps.v[fl] ** 2).sum(1))
    umax = float(speed.max())
    mu_phase = np.array([ph.mu for ph in scene.phases])
    ca = speed * mu_phase[ps.phase[fl]] / sigma  # each particle's |u| with its own phase's mu
    u_phase = {ph.name: float(speed[ps.phase[fl] == k].max()) for k, ph in enumerate(scene.phases)}
    t_sigma = math.sqrt(rho * R**3 / sigma)
    umax_hist = [float(np.sqrt((q.v[q.kind == 0] ** 2).sum(1)).max()) for _, q in snaps]
    r_dx = R / scene.dx
    tol_l = scaled_tolerance(TOL["laplace"], r_dx / TOL["r_over_dx"])
    metrics = {"t_end": t, "pressure_jump": dp, "laplace_error": abs(dp * R_end / sigma - 1.0),
               "laplace_error_R_eq": abs(dp / dp_ref - 1.0), "R_end": R_end,
               "R_over_dx": r_dx, "area_error": abs(a1 / a0 - 1.0),
               "circularity_rms": float(np.nanstd(rmax) / np.nanmean(rmax)),
               "mean_radius": float(np.nanmean(rmax)),
               "max_velocity": umax, "max_velocity_by_phase": u_phase,
               "capillary_number_parasitic": float(ca.max()),
               "capillary_number_parasitic_drop_mu": umax * mu / sigma,
               "t_over_capillary_time": t / t_sigma,
               "max_velocity_history": umax_hist,
               "mass_drift": abs(phase_sums(ps, idrop)[0] / phase_sums(ps0, idrop)[0] - 1.0),
               "pairing_at_end": pairing(ps, scene)}
    passed = (metrics["laplace_error"] <= tol_l and metrics["area_error"] <= TOL["area"]
              and metrics["capillary_number_parasitic"] <= TOL["capillary_number"]
              and t >= 10 * t_sigma)
    return {"metrics": metrics,
            "reference": {"source": "Laplace's law sigma / R in 2D, R = sqrt(A / pi) of the drop's "
                          "area at the end; incompressible: R_eq = s / sqrt(pi) "
                          "(validation-data 1e; PySPH square_droplet.py, Adami 2010)",
                          "pressure_jump": sigma / R_end, "pressure_jump_R_eq": dp_ref, "R_eq": R},
            "tolerance": {"laplace_error": tol_l, "area_error": TOL["area"],
                          "capillary_number_parasitic": TOL["capillary_number"],
                          "why": "validation-data 1e [S]: 5 % at R/dx >= 13 (relaxed as 1st order "
                                 "below), area 1 %, |u| mu / sigma < 1e-3 after 10 t_sigma"},
            "passed": bool(passed)}


def plot(rundir, scene, result, path) -> None:
    snaps = snapshots(rundir)
    idrop = _drop(scene)[0]
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.5))
    for (t, ps), st in ((snaps[0], "c."), (snaps[-1], "r.")):
        d = (ps.phase == idrop) & (ps.kind == 0)
        axs[0].plot(ps.x[d, 0], ps.x[d, 1], st, ms=2, label=f"t = {t:.2f}")
    R = SIDE / math.sqrt(math.pi)
    th = np.linspace(0, 2 * np.pi, 200)
    xc = shape(snaps[-1][1], idrop, scene.dx)[0]
    axs[0].plot(xc[0] + R * np.cos(th), xc[1] + R * np.sin(th), "k-", lw=0.8, label="R_eq")
    axs[0].set_aspect("equal")
    axs[0].legend(fontsize=7)
    t, ps = snaps[-1]
    r = np.sqrt(((ps.x - xc) ** 2).sum(1))
    axs[1].plot(r, ps.p - ps.p[r > 0.4].mean(), ".", ms=2)
    axs[1].axhline(result["reference"]["pressure_jump"], color="k", ls="--",
                   label="sigma / R (end area)")
    axs[1].set_xlabel("r")
    axs[1].set_ylabel("p - p_outside")
    axs[1].legend()
    fig.suptitle(f"{result['case']} N={result['resolution']}: jump error "
                 f"{100 * result['metrics']['laplace_error']:.1f} %")
    save(fig, path)
