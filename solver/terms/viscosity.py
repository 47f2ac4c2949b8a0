"""Viscous force of Cleary (1998), paper eq 5b, with the Szewc et al. (2012) mean
viscosity, eq 6."""

import numba as nb


@nb.njit(cache=True, inline="always")
def szewc_mean_viscosity(rho_a, rho_b, nu_a, nu_b):
    """mu_ab = 2 rho_a rho_b / (rho_a + rho_b) (nu_a + nu_b) / 2  (eq 6)."""
    return rho_a * rho_b / (rho_a + rho_b) * (nu_a + nu_b)


@nb.njit(cache=True, inline="always")
def cleary_pair(K, vol_b, mu_ab, u_dot_r, r2, eta2):
    """Scalar s with f_a,v += s grad_a W_ab:
    f_a,v = K sum_b V_b mu_ab (u_ab . r_ab) / (r_ab^2 + eta^2) grad W_ab  (eq 5b).

    K = 2 (d + 2) makes the sum reproduce mu lap(u) for a divergence-free field
    (Monaghan 2005, sec. 6.2); eta^2 = 0.01 h^2 guards r -> 0.
    """
    return K * vol_b * mu_ab * u_dot_r / (r2 + eta2)
