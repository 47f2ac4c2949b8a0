"""Pressure force between particles of different phases: the paper's "blending of the
pressure gradient at the interface" (section 2, citing Chaussonnet et al. 2019 without
the formula).

Chosen: the density-weighted inter-particle pressure of Hu & Adams (2006), JCP 213:844,
eqs. 8-10 (also Adami, Hu & Adams 2010, eq. 5, and Adami et al. 2013's multi-phase TVF):

    m_a du_a/dt  = -sum_b (V_a^2 + V_b^2) p~_ab grad_a W_ab,
    p~_ab        = (rho_b p_a + rho_a p_b) / (rho_a + rho_b).

Why this one. Across a heavy/light interface eq 5a puts the heavy particle's pressure
into the light particle's force: a 1 % density error of the liquid (p ~ rho0_l c^2 /
100) accelerates a gas particle 1000 x more than a liquid one, which is the numerical
instability the blending is there to damp. p~_ab is the pressure that makes p and
grad p / rho continuous at the interface (Hu & Adams 2006 derive it from the
inter-particle averaged pressure of a discontinuous density): at a liquid/gas pair it
is the gas pressure (weight rho_l / (rho_l + rho_g) ~ 1), so the interface pair force
is what the light phase itself can balance. It is symmetric in a, b, so momentum is
conserved exactly, and between particles of one phase with equal volumes it is eq 5a
(2 V^2 (p_a + p_b) / 2 = V_a V_b (p_a + p_b)); :mod:`solver.scheme` uses it only for
pairs of different phases, keeping eq 5a (the paper's) inside each phase. The
alternatives (Grenier et al. 2009's interface repulsion, Monaghan & Rafiee 2013's
repulsive term) add a tuned non-physical force; this one has no parameter.
"""

import numba as nb


@nb.njit(cache=True, inline="always")
def hu_adams_pressure_pair(p_a, p_b, rho_a, rho_b, vol_a, vol_b):
    """Scalar s with rho_a du_a/dt += s grad_a W_ab, the same normalisation as
    :func:`solver.terms.pressure.pressure_pair` (force per volume V_a / m_a * ...):

        s = -(V_a^2 + V_b^2) / V_a (rho_b p_a + rho_a p_b) / (rho_a + rho_b)

    (Hu & Adams 2006, eqs. 8-10).
    """
    p_ab = (rho_b * p_a + rho_a * p_b) / (rho_a + rho_b)
    return -(vol_a * vol_a + vol_b * vol_b) / vol_a * p_ab
