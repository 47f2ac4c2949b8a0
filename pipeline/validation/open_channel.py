"""2D channel with inlet and outlet: mass in = mass out at steady state, particle count
steady, outlet profile and axial pressure slope against the exact Poiseuille state,
no pressure blow-up and no wave trapped between the boundaries (validation-data 1h).

Steady-state figures are time means over the last quarter of the run (5 flow-through
times of 20), so single-snapshot particle noise does not decide them.
"""

from __future__ import annotations

import json

import numpy as np

from solver.io import list_snapshots, read_snapshot

from .plotting import save, plt

DEFAULT_RESOLUTION = 10
RESOLUTIONS = (10, 20, 40)
MAIN_ERROR = "outlet_profile_error"
#: validation-data 1h [S]: mass-flux balance < 1 % of m_in; N(t) steady within one inlet
#: layer; outlet profile within 2 %; slope within 5 %; reflected/trapped waves < 10 %.
TOL = {"mass_balance": 0.01, "outlet_profile_error": 0.02, "pressure_slope_error": 0.05,
       "pressure_fluctuation": 0.10}


def overrides(resolution: int) -> dict:
    return {"dx": 1.0 / resolution}


def _geometry(scene):
    H = scene.domain.hi[1] - scene.domain.lo[1]
    L = scene.domain.hi[0] - scene.domain.lo[0]
    U = scene.boundaries[0].velocity.U
    mu = scene.phases[0].mu
    return H, L, U, mu


def history(rundir, scene):
    H, L, U, mu = _geometry(scene)
    rows = []
    for snap in list_snapshots(rundir):
        ps, at = read_snapshot(snap)
        fl = ps.kind == 0
        x, p, u = ps.x[fl], ps.p[fl], ps.v[fl, 0]
        core = (x[:, 0] > 0.2 * L) & (x[:, 0] < 0.8 * L)
        slope = float(np.polyfit(x[core, 0], p[core], 1)[0]) if core.sum() > 3 else 0.0
        near = np.abs(x[:, 0] - (L - H)) < 0.5 * scene.dx + 1e-12
        eta = x[near, 1] / H
        prof_err = float(np.abs(u[near] - 6 * U * eta * (1 - eta)).max() / (1.5 * U)) if near.any() else 1.0
        probe = np.abs(x[:, 0] - 0.5 * L) < H / 2
        rows.append(dict(t=float(at["time"]), n_fluid=int(fl.sum()), slope=slope, prof_err=prof_err,
                         p_probe=float(p[probe].mean()) if probe.any() else 0.0,
                         p_abs_max=float(np.abs(p).max()),
                         mass=json.loads(at.get("boundary_mass", "{}")),
                         u_near=u[near].copy(), eta=eta))
    return rows


def evaluate(rundir, scene) -> dict:
    H, L, U, mu = _geometry(scene)
    rows = history(rundir, scene)
    t_end = rows[-1]["t"]
    late = [r for r in rows if r["t"] >= 0.75 * t_end]
    steady = [r for r in rows if r["t"] >= 0.15 * t_end]  # after 3 flow-through times
    slope_ex = -12 * mu * U / H**2
    dp = abs(slope_ex) * L
    slope = float(np.mean([r["slope"] for r in late]))
    m0, m1 = late[0]["mass"], late[-1]["mass"]
    m_in = m1.get("inlet", 0.0) - m0.get("inlet", 0.0)
    m_out = -(m1.get("outlet", 0.0) - m0.get("outlet", 0.0))
    # time-mean outlet-near profile error over the late snapshots, per layer of dx: each
    # particle against the parabola at its own height (at the bin centre instead, the
    # parabola's wall slope 6 U / H turned the near-wall particles' offset from the centre
    # into a 1-2 % "error" of its own)
    eta = np.concatenate([r["eta"] for r in late])
    res = np.concatenate([r["u_near"] for r in late]) - 6 * U * eta * (1 - eta)
    bins = np.linspace(0, 1, int(round(H / scene.dx)) + 1)
    idx = np.clip(np.digitize(eta, bins) - 1, 0, len(bins) - 2)
    mean_res = np.array([res[idx == b].mean() for b in range(len(bins) - 1)])
    prof_err = float(np.abs(mean_res).max() / (1.5 * U))
    n = np.array([r["n_fluid"] for r in steady])
    layer = int(round(H / scene.dx))
    pp = np.array([r["p_probe"] for r in late])
    metrics = {
        "t_end": t_end, "flow_through_times": t_end * U / L,
        "mass_in": m_in, "mass_out": m_out,
        "mass_balance": abs(m_in - m_out) / m_in if m_in > 0 else 1.0,
        "n_fluid_range_steady": int(n.max() - n.min()), "inlet_layer": layer,
        "outlet_profile_error": prof_err,
        "pressure_slope": slope, "pressure_slope_error": abs(slope / slope_ex - 1.0),
        "pressure_fluctuation": float(pp.std() / dp),
        "max_abs_pressure_over_dp": max(r["p_abs_max"] for r in rows) / dp,
    }
    passed = (metrics["mass_balance"] <= TOL["mass_balance"] and metrics["n_fluid_range_steady"] <= 2 * layer
              and prof_err <= TOL["outlet_profile_error"]
              and metrics["pressure_slope_error"] <= TOL["pressure_slope_error"]
              and metrics["pressure_fluctuation"] <= TOL["pressure_fluctuation"]
              and metrics["max_abs_pressure_over_dp"] < 10.0)
    return {"metrics": metrics,
            "reference": {"source": "plane Poiseuille: u = 6 U y/H (1 - y/H), dp/dx = -12 mu U / H^2 "
                          "(validation-data 1h)", "pressure_slope": slope_ex},
            "tolerance": {**TOL, "n_fluid_range_steady": "<= one inlet layer either way (2 layers)",
                          "max_abs_pressure_over_dp": 10.0,
                          "why": "validation-data 1h [S]; time means over the last 5 flow-through times"},
            "passed": passed}


def plot(rundir, scene, result, path) -> None:
    rows = history(rundir, scene)
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.5))
    axs[0].plot([r["t"] for r in rows], [r["n_fluid"] for r in rows], "o-")
    axs[0].set_xlabel("t [s]")
    axs[0].set_ylabel("fluid particles")
    e = np.linspace(0, 1, 50)
    U = scene.boundaries[0].velocity.U
    last = rows[-1]
    axs[1].plot(last["u_near"], last["eta"], ".", label="SPH near outlet")
    axs[1].plot(6 * U * e * (1 - e), e, "k-", label="parabola")
    axs[1].set_xlabel("u [m/s]")
    axs[1].set_ylabel("y / H")
    axs[1].legend()
    save(fig, path)
