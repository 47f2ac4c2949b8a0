"""Density by kernel summation, paper eq 3 (Espanol & Revenga 2003)."""

import math

import numba as nb
import numpy as np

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


@nb.njit(cache=True, inline="always")
def continuity_pair(rho_a, vol_b, u_dot_gradw):
    """d rho_a / dt += rho_a V_b (u_a - u_b) . grad_a W_ab: the continuity equation
    -rho div(u) in SPH form (Monaghan 2005, eq. 4.4 with V_b = m_b / rho_b)."""
    return rho_a * vol_b * u_dot_gradw


@nb.njit(cache=True, inline="always")
def delta_diffusion_pair(delta, h, c, rho_a, rho_b, vol_b, gw):
    """d rho_a / dt += delta h c V_b psi_ab . grad_a W_ab with psi_ab = 2 (rho_b - rho_a)
    (r_b - r_a) / r^2 (Molteni & Colagrossi 2009, CPC 180:861, eq. 9; delta = 0.1).
    With grad_a W_ab = (r_a - r_b) gw this is 2 delta h c V_b (rho_a - rho_b) gw."""
    return 2.0 * delta * h * c * vol_b * (rho_a - rho_b) * gw


def make_renormalised_density_gradient(dw):
    """<grad rho>^L_a = L_a sum_b V_b (rho_b - rho_a) grad_a W_ab with the correction matrix
    L_a = [sum_b V_b (r_b - r_a) (x) grad_a W_ab]^-1 (exact for linear fields, also with
    a truncated kernel at a free surface); Antuono, Colagrossi, Marrone & Molteni 2010,
    CPC 181:532, eq. (10). Fluid rows only; a singular L (isolated particle) gives 0."""

    @nb.njit(cache=True, parallel=True)
    def density_gradient(x, rho, vol, kind, nbr, count, h, norm, length, periodic, out):
        n, dim = x.shape
        for i in nb.prange(n):
            for k in range(dim):
                out[i, k] = 0.0
            if kind[i] != 0:
                continue
            M = np.zeros((dim, dim))
            g = np.zeros(dim)
            d = np.zeros(dim)
            for jj in range(count[i]):
                j = nbr[i, jj]
                if kind[j] > 2:
                    continue
                r2 = 0.0
                for k in range(dim):
                    d[k] = min_image(x[i, k] - x[j, k], k, length, periodic)
                    r2 += d[k] * d[k]
                r = math.sqrt(r2)
                gw = dw(r, h, norm) / r * vol[j]  # grad_a W_ab = d * gw
                for k in range(dim):
                    g[k] += (rho[j] - rho[i]) * gw * d[k]
                    for l in range(dim):
                        M[k, l] -= d[k] * gw * d[l]  # (r_b - r_a)_k (grad_a W)_l
            det = np.linalg.det(M)
            if abs(det) < 1e-6:
                continue
            L = np.linalg.inv(M)
            for k in range(dim):
                s = 0.0
                for l in range(dim):
                    s += L[k, l] * g[l]  # grad rho = L^T g in this index order (M symmetric)
                out[i, k] = s

    return density_gradient
