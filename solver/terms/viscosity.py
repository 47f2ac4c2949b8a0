"""Viscous force of Cleary (1998), paper eq 5b, with the Szewc et al. (2012) mean
viscosity, eq 6."""

import numba as nb


@nb.njit(cache=True, inline="always")
def szewc_mean_viscosity(rho_a, rho_b, mu_a, mu_b):
    """mu_ab = 2 rho_a rho_b / (rho_a + rho_b) (nu_a + nu_b) / 2  (eq 6), with nu = mu / rho
    as (rho_b mu_a + rho_a mu_b) / (rho_a + rho_b): one division per pair, not three."""
    return (rho_b * mu_a + rho_a * mu_b) / (rho_a + rho_b)


@nb.njit(cache=True, inline="always")
def cleary_pair(K, vol_b, mu_ab, u_dot_r, r2, eta2):
    """Scalar s with f_a,v += s grad_a W_ab:
    f_a,v = K sum_b V_b mu_ab (u_ab . r_ab) / (r_ab^2 + eta^2) grad W_ab  (eq 5b).

    K = 2 (d + 2) makes the sum reproduce mu lap(u) for a divergence-free field
    (Monaghan 2005, sec. 6.2); eta^2 = 0.01 h^2 guards r -> 0.
    """
    return K * vol_b * mu_ab * u_dot_r / (r2 + eta2)


@nb.njit(cache=True, inline="always")
def morris_pair(vol_b, mu_ab, r2, gw, eta2):
    """Scalar s with f_a,v += s u_ab (Morris, Fox & Zhu 1997, JCP 136:214, eq. 8):
    f_a,v = sum_b V_b 2 mu_ab (r_ab . grad_a W_ab) / (r_ab^2 + eta^2) u_ab,
    with r_ab . grad_a W_ab = r^2 gw. Only the kernel's second moment enters, which a
    Cartesian lattice reproduces at h = dx (eq 5b's fourth moment it does not: its
    shear component is 17 % (2D) / 12 % (3D) low there); it does not conserve angular
    momentum exactly, which eq 5b does.
    """
    return 2.0 * vol_b * mu_ab * r2 * gw / (r2 + eta2)
