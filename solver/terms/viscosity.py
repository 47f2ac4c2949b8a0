"""Viscous force of Cleary (1998), paper eq 5b, or of Morris et al. (1997), with the
Szewc et al. (2012) mean viscosity, eq 6.

A pass divides once per pair: the denominators of eq 6 (rho_a + rho_b), of the viscous
term (r^2 + eta^2) and the 1/r of the kernel gradient share one reciprocal
(:func:`viscous_denominator`): division and sqrt share one unit of the core; three
divisions as one took 7 % off the Taylor-Green force pass (eq 5b) and 10 % off the 3D
shear wave's (Morris).
"""

import numba as nb


@nb.njit(cache=True, inline="always")
def szewc_viscosity_numerator(rho_a, rho_b, mu_a, mu_b):
    """(rho_a + rho_b) mu_ab of eq 6, mu_ab = 2 rho_a rho_b / (rho_a + rho_b) (nu_a + nu_b) / 2
    with nu = mu / rho, i.e. mu_ab = (rho_b mu_a + rho_a mu_b) / (rho_a + rho_b)."""
    return rho_b * mu_a + rho_a * mu_b


@nb.njit(cache=True, inline="always")
def viscous_denominator(rho_a, rho_b, r2, eta2):
    """(rho_a + rho_b) (r_ab^2 + eta^2): what :func:`cleary_pair` and :func:`morris_pair`
    divide by, given as its reciprocal ``inv_den``."""
    return (rho_a + rho_b) * (r2 + eta2)


@nb.njit(cache=True, inline="always")
def cleary_pair(K, vol_b, mu_num, u_dot_r, inv_den):
    """Scalar s with f_a,v += s grad_a W_ab:
    f_a,v = K sum_b V_b mu_ab (u_ab . r_ab) / (r_ab^2 + eta^2) grad W_ab  (eq 5b),
    with mu_ab (rho_a + rho_b) = ``mu_num`` (eq 6) and ``inv_den`` = 1 / viscous_denominator.

    K = 2 (d + 2) makes the sum reproduce mu lap(u) for a divergence-free field
    (Monaghan 2005, sec. 6.2); eta^2 = 0.01 h^2 guards r -> 0.
    """
    return K * vol_b * mu_num * u_dot_r * inv_den


@nb.njit(cache=True, inline="always")
def morris_pair(vol_b, mu_num, r2, gw, inv_den):
    """Scalar s with f_a,v += s u_ab (Morris, Fox & Zhu 1997, JCP 136:214, eq. 8):
    f_a,v = sum_b V_b 2 mu_ab (r_ab . grad_a W_ab) / (r_ab^2 + eta^2) u_ab,
    with r_ab . grad_a W_ab = r^2 gw, ``mu_num`` and ``inv_den`` as in :func:`cleary_pair`.
    Only the kernel's second moment enters, which a Cartesian lattice reproduces at h = dx
    (eq 5b's fourth moment it does not: its shear component is 17 % (2D) / 12 % (3D) low
    there); it does not conserve angular momentum exactly, which eq 5b does.
    """
    return 2.0 * vol_b * mu_num * r2 * gw * inv_den
