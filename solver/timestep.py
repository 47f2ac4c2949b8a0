"""Time step of paper eq 9: the minimum over particles of four criteria.

The viscous coefficient C2 depends on the viscous operator and the integrator. The
predictor-corrector (solver.integrator) puts the predicted velocity v^n + dt a^n into
the viscous term, which for du/dt = -lambda u is stable for lambda dt < 1 (half of
forward Euler's range). The largest eigenvalue of the viscous sum on a lattice (the
grid-scale mode k = pi / dx), computed from the quintic kernel:

    Cleary eq 5b (K = 2(d + 2)):  lambda_max = 10.3 nu / h^2 (2D), 9.7-10.6 (3D)
    Morris 1997:                  lambda_max =  3.8 nu / h^2 (2D), 3.9 (3D)

so C2 < 0.097 with eq 5b and < 0.26 with Morris's form (eta^2 = 0.01 h^2 included;
tests/solver/test_physics.py measures both): the paper's C2 = 0.25 is only
safe with Morris's term. The Wendland C2 kernel (h = 1.6 dx) has 17.3 and 6.2 nu / h^2:
C2 < 0.058 and < 0.16. Where viscosity sets dt (low-Re cases) a scene with eq 5b
sets C2 <= 0.09 (e.g. config/validation/square-droplet.yaml).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .terms.eos import effective_sound_speed

CRITERIA = ("convection (C1)", "viscosity (C2)", "surface tension (C3)", "acceleration (C4)")


@nb.njit(cache=True, parallel=True)
def eq9_limits(v, a, rho, phase, kind, rho0, c, gamma, mu, sigma, h, C1, C2, C3, C4,
               use_visc, use_st):
    """Per-criterion minima of eq 9 over fluid particles:

    dt = min_a( C1 h / (|u_a| + c_a), C2 h^2 / nu_a, C3 sqrt(rho_a h^3 / (2 pi sigma_a)),
                C4 sqrt(h / |a_a|) ),

    with c_a the effective sound speed of eq 8.
    """
    n, dim = v.shape
    big = np.inf
    m1 = big
    m2 = big
    m3 = big
    m4 = big
    for i in nb.prange(n):
        if kind[i] != 0:
            continue
        k = phase[i]
        u2 = 0.0
        a2 = 0.0
        for d in range(dim):
            u2 += v[i, d] * v[i, d]
            a2 += a[i, d] * a[i, d]
        ce = effective_sound_speed(rho[i], rho0[k], c[k], gamma[k])
        m1 = min(m1, C1 * h / (math.sqrt(u2) + ce))
        if use_visc and mu[k] > 0.0:
            m2 = min(m2, C2 * h * h * rho[i] / mu[k])
        if use_st and sigma[k] > 0.0:
            m3 = min(m3, C3 * math.sqrt(rho[i] * h * h * h / (2.0 * math.pi * sigma[k])))
        if a2 > 0.0:
            m4 = min(m4, C4 * math.sqrt(h / math.sqrt(a2)))
    out = np.empty(4)
    out[0] = m1
    out[1] = m2
    out[2] = m3
    out[3] = m4
    return out


def time_step(limits: np.ndarray) -> tuple[float, str]:
    """dt and the name of the limiting criterion."""
    k = int(np.argmin(limits))
    return float(limits[k]), CRITERIA[k]
