"""Inlet velocity profiles (paper section 5): laminar and turbulent (mean power law,
no fluctuations) axial profiles for channels, pipes and annuli, and the Rankine-like
swirl scaled from a swirl number by eq 12.

Eq 12 as printed has R inside the denominator integral, which is not dimensionless;
the standard swirl number (Gupta, Lilley & Syred 1984) it abbreviates is used:

    S_w = int rho r u_theta u_z dS / (R int rho u_z^2 dS),   R = R_out,

so that S_w ~ C_w / (R U_z) ~ u_theta(R_out) / U_z as the paper states.
"""

from __future__ import annotations

import numpy as np

#: exponent of the turbulent mean profile u ~ (distance to wall)^(1/7)
POWER_LAW_N = 7.0


def _grid(r_in: float, r_out: float, n: int = 4001) -> np.ndarray:
    return np.linspace(r_in, r_out, n)


def axial_shape(r: np.ndarray, r_in: float, r_out: float, kind: str) -> np.ndarray:
    """Unnormalised axial profile on an annulus r_in <= r <= r_out (r_in = 0: pipe).

    laminar: annular Poiseuille (pipe: parabola); turbulent: (wall distance / half gap)^(1/7);
    uniform: 1.
    """
    r = np.asarray(r, float)
    if kind == "uniform":
        return np.ones_like(r)
    if kind == "laminar":
        if r_in <= 0.0:
            return np.clip(1.0 - (r / r_out) ** 2, 0.0, None)
        lnr = np.log(r_out / r_in)
        with np.errstate(divide="ignore"):
            f = (r_out**2 - r**2) + (r_out**2 - r_in**2) * np.log(np.maximum(r, 1e-300) / r_out) / lnr
        return np.clip(f, 0.0, None)
    if kind == "turbulent":
        half = (r_out - r_in) / (1.0 if r_in <= 0.0 else 2.0)
        d = (r_out - r) if r_in <= 0.0 else np.minimum(r - r_in, r_out - r)
        return np.clip(d / half, 0.0, None) ** (1.0 / POWER_LAW_N)
    raise ValueError(f"unknown axial profile {kind!r}: use uniform, laminar or turbulent")


def axial_profile(r, r_in: float, r_out: float, kind: str, U_bulk: float) -> np.ndarray:
    """Axial velocity with bulk (area-mean) velocity U_bulk on the annulus."""
    g = _grid(r_in, r_out)
    f = axial_shape(g, r_in, r_out, kind)
    mean = np.trapezoid(f * g, g) / np.trapezoid(g, g) if r_out > r_in else 1.0
    return U_bulk * axial_shape(r, r_in, r_out, kind) / mean


def channel_profile(eta, kind: str, U_bulk: float) -> np.ndarray:
    """2D channel across eta = (y - y0) / H in [0, 1] with bulk velocity U_bulk."""
    eta = np.asarray(eta, float)
    if kind == "uniform":
        f = lambda e: np.ones_like(e)
    elif kind == "laminar":
        f = lambda e: np.clip(e * (1 - e), 0, None)
    elif kind == "turbulent":
        f = lambda e: np.clip(1 - np.abs(2 * e - 1), 0, None) ** (1 / POWER_LAW_N)
    else:
        raise ValueError(f"unknown axial profile {kind!r}: use uniform, laminar or turbulent")
    g = np.linspace(0, 1, 4001)
    return U_bulk * f(eta) / np.trapezoid(f(g), g)


def swirl_shape(r, r_in: float, r_out: float, delta: float) -> np.ndarray:
    """u_theta for C_w = 1: constant angular momentum r u_theta = 1 in the free flow,
    falling linearly to 0 at the walls over boundary layers of thickness ``delta``
    (a pipe, r_in = 0, gets a solid-body core of radius delta instead)."""
    r = np.asarray(r, float)
    ut = 1.0 / np.maximum(r, 1e-300)
    a, b = r_in + delta, r_out - delta
    if r_in > 0.0:
        ut = np.where(r < a, (r - r_in) / delta / a, ut)
    else:
        ut = np.where(r < delta, r / delta**2, ut)
    ut = np.where(r > b, (r_out - r) / delta / b, ut)
    return np.clip(ut, 0.0, None) * (r >= r_in) * (r <= r_out)


def swirl_number(r, u_theta, u_z, R: float, weights=None, rho=None) -> float:
    """Left-hand integral of eq 12 (standard form) from samples: weights are the area
    elements dS (default: ring areas 2 pi r dr of a uniform radial grid)."""
    r, ut, uz = (np.asarray(a, float) for a in (r, u_theta, u_z))
    w = 2 * np.pi * r if weights is None else np.asarray(weights, float)
    rho = 1.0 if rho is None else np.asarray(rho, float)
    return float((rho * r * ut * uz * w).sum() / (R * (rho * uz * uz * w).sum()))


def swirl_scale(S_w: float, r_in: float, r_out: float, delta: float, axial_kind: str,
                U_bulk: float) -> float:
    """C_w such that the swirl of ``swirl_shape`` on the axial profile has number S_w."""
    g = _grid(r_in, r_out)
    uz = axial_profile(g, r_in, r_out, axial_kind, U_bulk)
    unit = swirl_number(g, swirl_shape(g, r_in, r_out, delta), uz, r_out)
    return S_w / unit
