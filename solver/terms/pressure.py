"""Pressure force, paper eq 5a."""

import numba as nb


@nb.njit(cache=True, inline="always")
def pressure_pair(p_a, p_b, vol_b):
    """Scalar s with f_a,p += s grad_a W_ab:  f_a,p = -sum_b V_b (p_a + p_b) grad W_ab (eq 5a).

    Divided by rho_a this is antisymmetric in a, b once multiplied by m_a, so total
    linear momentum is conserved exactly.
    """
    return -vol_b * (p_a + p_b)
