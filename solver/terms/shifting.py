"""Particle shifting after Sun, Colagrossi, Marrone & Zhang (2017), "The delta-plus
SPH model", CMAME 315:25-49, eq. (23):

    dr_a = -CFL Ma (2h)^2 sum_b [1 + A (W_ab / W(dx))^n] grad_a W_ab V_b,

with A = 0.2, n = 4. Their (2h) is the kernel support radius, here R = 3h; CFL is
C1 of eq 9 and Ma = max|u| / c. The velocity is then Taylor-corrected,
v_a += (grad v)_a . dr_a, so the shift moves the particle, not the flow.
"""

import math

import numba as nb

from ..neighbours import wrap_into_box


@nb.njit(cache=True, inline="always")
def shifting_weight(w_ab, w_dx, A, n):
    """1 + A (W_ab / W(dx))^n: the tensile-instability term of Sun 2017 eq. (23).
    Sun's n = 4 as two squarings: a general power is a pow() call per pair."""
    q = w_ab / w_dx
    if n == 4.0:
        q *= q
        return 1.0 + A * q * q
    return 1.0 + A * q ** n


@nb.njit(cache=True, parallel=True)
def max_fluid_speed(v, kind):
    """max |u_a| over fluid particles (0 without any): Ma = max|u| / c of eq. (23)."""
    n, dim = v.shape
    u2max = 0.0
    for i in nb.prange(n):
        u2 = 0.0
        if kind[i] == 0:
            for k in range(dim):
                u2 += v[i, k] * v[i, k]
        u2max = max(u2max, u2)
    return math.sqrt(u2max)


@nb.njit(cache=True, parallel=True)
def apply_shift(x, v, kind, gradc, gradv, coeff, cap, correct_velocity, lo, length, periodic):
    """x_a += dr_a = -coeff grad C_a, |dr_a| <= cap; v_a += grad(v)_a . dr_a; positions
    folded back into the box along periodic axes."""
    n, dim = x.shape
    for i in nb.prange(n):
        if kind[i] != 0:
            continue
        dr2 = 0.0
        for k in range(dim):
            dr2 += (coeff * gradc[i, k]) ** 2
        scale = coeff
        if dr2 > cap * cap:
            scale = coeff * cap / math.sqrt(dr2)
        for k in range(dim):
            dk = -scale * gradc[i, k]
            x[i, k] += dk
            if periodic[k]:
                x[i, k] = wrap_into_box(x[i, k], lo[k], length[k])
            if correct_velocity:
                for l in range(dim):
                    v[i, l] += gradv[i, l, k] * dk
