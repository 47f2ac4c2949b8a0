"""Density by kernel summation, paper eq 3 (Espanol & Revenga 2003)."""

import math

import numba as nb

from ..neighbours import min_image


def make_summation_density(w):
    """Build the pass rho_a = m_a / V_a, V_a = 1 / sum_b W_ab (eq 3), self included.

    The sum runs over every neighbour whatever its phase or kind, but depends only on
    positions: no density diffuses across an interface (Hu & Adams 2006).
    """

    @nb.njit(cache=True, parallel=True)
    def summation_density(x, m, nbr, count, h, norm, length, periodic, rho, vol):
        n, dim = x.shape
        w0 = w(0.0, h, norm)
        for i in nb.prange(n):
            s = w0
            for jj in range(count[i]):
                j = nbr[i, jj]
                r2 = 0.0
                for k in range(dim):
                    d = min_image(x[i, k] - x[j, k], k, length, periodic)
                    r2 += d * d
                s += w(math.sqrt(r2), h, norm)
            vol[i] = 1.0 / s
            rho[i] = m[i] * s

    return summation_density
