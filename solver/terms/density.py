"""Density by kernel summation, paper eq 3 (Espanol & Revenga 2003)."""


import numba as nb
import numpy as np

from ..kernels import PAIR_FASTMATH, kernel_dw, kernel_w
from ..neighbours import n_row_chunks, row_chunk, row_separations


def make_summation_density(kernel_id: int, dim: int):
    """Build the pass rho_a = m_a / V_a, V_a = 1 / sum_b W_ab (eq 3), self included.

    The sum runs over every neighbour whatever its phase or kind, but depends only on
    positions: no density diffuses across an interface (Hu & Adams 2006).
    """
    DIM, KID = dim, kernel_id

    @nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
    def summation_density(x, m, nbr, count, h, norm, length, periodic, rho, vol):
        n = x.shape[0]
        dim = DIM  # a compile-time constant: no work on absent components
        w0 = kernel_w(KID, 0.0, h, norm)
        for c in nb.prange(n_row_chunks(n)):
            sep = np.empty((4, nbr.shape[1]))
            start, stop = row_chunk(c, n)
            for i in range(start, stop):
                cnt = count[i]
                row_separations(x, i, nbr, cnt, dim, length, periodic, sep)
                s = w0
                for jj in range(cnt):
                    s += kernel_w(KID, sep[3, jj], h, norm)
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


def make_renormalised_density_gradient(kernel_id: int, dim: int):
    """<grad rho>^L_a = L_a sum_b V_b (rho_b - rho_a) grad_a W_ab with the correction matrix
    L_a = [sum_b V_b (r_b - r_a) (x) grad_a W_ab]^-1 (exact for linear fields, also with
    a truncated kernel at a free surface); Antuono, Colagrossi, Marrone & Molteni 2010,
    CPC 181:532, eq. (10). Fluid rows only; a singular L (isolated particle) gives 0."""
    DIM, KID = dim, kernel_id

    @nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
    def density_gradient(x, rho, vol, kind, nbr, count, h, norm, length, periodic, out):
        n = x.shape[0]
        dim = DIM  # a compile-time constant: no work on absent components
        for c in nb.prange(n_row_chunks(n)):
            sep = np.empty((4, nbr.shape[1]))
            start, stop = row_chunk(c, n)
            for i in range(start, stop):
                for k in range(dim):
                    out[i, k] = 0.0
                if kind[i] != 0:
                    continue
                cnt = count[i]
                row_separations(x, i, nbr, cnt, dim, length, periodic, sep)
                for jj in range(cnt):  # sep[3] := dW/dr / r, a loop LLVM vectorises
                    sep[3, jj] = kernel_dw(KID, sep[3, jj], h, norm) / sep[3, jj]
                density_gradient_row(i, rho, vol, kind, nbr, cnt, dim, sep, out)

    return density_gradient


@nb.njit(cache=True, inline="always")
def density_gradient_row(i, rho, vol, kind, nbr, cnt, dim, sep, out):
    """Row i of :func:`make_renormalised_density_gradient` from its pair geometry ``sep``
    (separations, sep[3] = dW/dr / r)."""
    # M = sum V (r_b - r_a) (x) grad_a W (symmetric), g = sum V (rho_b - rho_a) grad_a W
    m00 = m01 = m02 = m11 = m12 = m22 = 0.0
    g0 = g1 = g2 = 0.0
    for jj in range(cnt):
        j = nbr[i, jj]
        if kind[j] > 2:
            continue
        d0 = sep[0, jj]
        d1 = sep[1, jj] if dim > 1 else 0.0
        d2 = sep[2, jj] if dim > 2 else 0.0
        gw = sep[3, jj] * vol[j]  # grad_a W_ab V_b = d * gw
        dr = (rho[j] - rho[i]) * gw
        g0 += dr * d0
        g1 += dr * d1
        g2 += dr * d2
        m00 -= d0 * d0 * gw
        m01 -= d0 * d1 * gw
        m02 -= d0 * d2 * gw
        m11 -= d1 * d1 * gw
        m12 -= d1 * d2 * gw
        m22 -= d2 * d2 * gw
    if dim == 2:
        det = m00 * m11 - m01 * m01
        if abs(det) < 1e-6:
            return
        out[i, 0] = (m11 * g0 - m01 * g1) / det
        out[i, 1] = (m00 * g1 - m01 * g0) / det
    elif dim == 3:
        c00 = m11 * m22 - m12 * m12
        c01 = m02 * m12 - m01 * m22
        c02 = m01 * m12 - m02 * m11
        det = m00 * c00 + m01 * c01 + m02 * c02
        if abs(det) < 1e-6:
            return
        c11 = m00 * m22 - m02 * m02
        c12 = m01 * m02 - m00 * m12
        c22 = m00 * m11 - m01 * m01
        out[i, 0] = (c00 * g0 + c01 * g1 + c02 * g2) / det
        out[i, 1] = (c01 * g0 + c11 * g1 + c12 * g2) / det
        out[i, 2] = (c02 * g0 + c12 * g1 + c22 * g2) / det
    elif m00 > 1e-6:
        out[i, 0] = g0 / m00
