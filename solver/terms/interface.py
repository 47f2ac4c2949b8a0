"""Pressure force between particles of different phases: the paper's "blending of the
pressure gradient at the interface" (section 2, citing Chaussonnet et al. 2019 without
the formula). Two published interface forms, chosen per scene
(``physics.interface_pressure``); inside each phase the paper's eq 5a is kept.

``hu_adams`` (default): the number-density form of Hu & Adams (2006), JCP 213:844
(their pressure term (p_a / sigma_a^2 + p_b / sigma_b^2) with the number density
sigma_a = sum_b W_ab = 1 / V_a),

    m_a du_a/dt = -sum_b (p_a V_a^2 + p_b V_b^2) grad_a W_ab.

It is the force that follows from a particle Lagrangian with the summation density of
eq 3 (rho_a = m_a sum_b W_ab), so with eq 3 the pressure forces conserve energy
exactly (up to the time integration); with equal volumes it is eq 5a.

``density_weighted``: the inter-particle averaged pressure of Adami, Hu & Adams (2010),
JCP 229:5011, eq. 5 (also Adami, Hu & Adams 2012, JCP 231:7057, eqs. 4-5),

    m_a du_a/dt = -sum_b (V_a^2 + V_b^2) p~_ab grad_a W_ab,
    p~_ab       = (rho_b p_a + rho_a p_b) / (rho_a + rho_b),

which at a liquid/gas pair is the gas pressure: the gas does not feel the liquid's
pressure noise. Measured on the liquid-sheet case (ratio 93, 100 m/s gas shear,
summation density eq 3): unstable. The liquid's summation density counts the gas
particles sliding past (a liquid row's density, hence its stiff gamma = 7 pressure,
oscillates at U / dx), but the gas never feels that pressure back (weight
rho_g / (rho_g + rho_l) = 1 %): the pair force is not the gradient of the summation
density's energy, and the sliding gas pumps its kinetic energy into a layer-wise
oscillation of the liquid rows (N = 20, p_back = 1e4 Pa: KE rose to 5.8 x KE(0),
liquid pressure to -1e7 Pa, diverged at t = 5.9e-5 s; p_back = 3e5 Pa: diverged at
9.1e-5 s). The ``hu_adams`` form runs the case to its end with KE falling
monotonically at the same time step. ``density_weighted`` suits the continuity density of Adami's
transport-velocity schemes, where rho does not depend on the other phase's positions.

Both are symmetric in a, b: total momentum is conserved exactly.
"""

import numba as nb


@nb.njit(cache=True, inline="always")
def number_density_pressure_pair(p_a, p_b, vol_a, vol_b):
    """Scalar s with rho_a du_a/dt += s grad_a W_ab, the normalisation of
    :func:`solver.terms.pressure.pressure_pair` (force per volume, V_a / m_a * ...):

        s = -(p_a V_a^2 + p_b V_b^2) / V_a      (Hu & Adams 2006).
    """
    return -(p_a * vol_a * vol_a + p_b * vol_b * vol_b) / vol_a


@nb.njit(cache=True, inline="always")
def density_weighted_pressure_pair(p_a, p_b, rho_a, rho_b, vol_a, vol_b):
    """Scalar s with rho_a du_a/dt += s grad_a W_ab (same normalisation):

        s = -(V_a^2 + V_b^2) / V_a (rho_b p_a + rho_a p_b) / (rho_a + rho_b)

    (Adami, Hu & Adams 2010, eq. 5).
    """
    p_ab = (rho_b * p_a + rho_a * p_b) / (rho_a + rho_b)
    return -(vol_a * vol_a + vol_b * vol_b) / vol_a * p_ab
