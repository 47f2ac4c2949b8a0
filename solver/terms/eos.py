"""Equation of state (Cole 1965), paper eq 7, and the effective sound speed, eq 8."""

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def cole_pressure(rho, rho0, c, gamma, p_back):
    """p = rho0 c^2 / gamma [(rho / rho0)^gamma - 1] + p_back  (eq 7).

    gamma = 1 is the isothermal limit p = c^2 (rho - rho0) + p_back, used for the gas
    so that c is the real speed of sound (eq 8).
    """
    if gamma == 1.0:
        return c * c * (rho - rho0) + p_back
    return rho0 * c * c / gamma * ((rho / rho0) ** gamma - 1.0) + p_back


@nb.njit(cache=True, inline="always")
def eos_density(p, rho0, c, gamma, p_back):
    """Eq 7 solved for rho; clipped at 1e-3 rho0 so a strong suction stays finite."""
    if gamma == 1.0:
        rho = rho0 + (p - p_back) / (c * c)
    else:
        base = 1.0 + gamma * (p - p_back) / (rho0 * c * c)
        rho = rho0 * base ** (1.0 / gamma) if base > 0.0 else 0.0
    return max(rho, 1e-3 * rho0)


@nb.njit(cache=True)
def apply_inverse_eos(idx, p, phase, rho0, c, gamma, p_back, rho):
    """rho of the particles ``idx`` from their pressure by eq 7 inverted, each with its
    own phase's data."""
    for q in range(idx.size):
        i = idx[q]
        k = phase[i]
        rho[i] = eos_density(p[i], rho0[k], c[k], gamma[k], p_back[k])


@nb.njit(cache=True, inline="always")
def effective_sound_speed(rho, rho0, c, gamma):
    """c_eff = sqrt(dp/drho) = c sqrt((rho / rho0)^(gamma - 1))  (eq 8)."""
    if gamma == 1.0:
        return c
    return c * math.sqrt((rho / rho0) ** (gamma - 1.0))


@nb.njit(cache=True)
def apply_eos(rho, phase, rho0, c, gamma, p_back, p):
    """Per-particle pressure from density by eq 7 with the particle's phase data."""
    for i in range(rho.size):
        k = phase[i]
        p[i] = cole_pressure(rho[i], rho0[k], c[k], gamma[k], p_back[k])


def pressure(rho: np.ndarray, phase: np.ndarray, table) -> np.ndarray:
    """Vectorised convenience for tests and post-processing."""
    p = np.empty_like(rho)
    apply_eos(rho, phase, table.rho0, table.c, table.gamma, table.p_back, p)
    return p


def internal_energy(rho: np.ndarray, rho0: float, c: float, gamma: float, p_back: float) -> np.ndarray:
    """Specific internal energy of eq 7, e(rho) = int_rho0^rho p / rho'^2 drho', so that
    sum_a m_a e(rho_a) is the potential of the pressure force (eq 5a to second order in
    rho / rho0 - 1; Price 2012, JCP 231:759, sec. 3.2). With B = rho0 c^2 / gamma:

        e = B / (rho0 (gamma - 1)) [(rho / rho0)^(gamma - 1) - 1] + (B - p_back) (1 / rho - 1 / rho0)

    and, for gamma = 1, e = c^2 ln(rho / rho0) + (c^2 rho0 - p_back) (1 / rho - 1 / rho0)."""
    rho = np.asarray(rho, dtype=np.float64)
    B = rho0 * c * c / gamma
    tail = (B - p_back) * (1.0 / rho - 1.0 / rho0)
    if gamma == 1.0:
        return c * c * np.log(rho / rho0) + tail
    return B / (rho0 * (gamma - 1.0)) * ((rho / rho0) ** (gamma - 1.0) - 1.0) + tail
