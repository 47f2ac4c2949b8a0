"""Surface tension by the continuum surface force (CSF, Brackbill et al. 1992), paper
eq 5d, in the multi-phase SPH form of Hu & Adams (2006) and Adami, Hu & Adams (2010):

    f_a,st = -(sigma kappa delta_S n)_a  ~  -kappa_a (sigma grad c)_a      (eq 5d, per volume)

1. Colour gradient (Adami 2010 eqs. 14-15, Hu & Adams 2006 eq. 24), with the colour
   of particle b *as seen from a*: c_b = 1 where b is of another phase, 0 otherwise
   (so c_a = 0 and the sum is a difference form, exactly zero inside a phase):

       (grad c)_a = 1 / V_a sum_b (V_a^2 + V_b^2) c~_ab grad_a W_ab,
       c~_ab      = rho_a / (rho_a + rho_b) c_b   (the density-weighted inter-particle
                                                  colour, eq. 15 with c_a = 0)

   It points from a's phase into the other one. The phase-pair weighted version,
   (sigma grad c)_a, has sigma_{phase_a, phase_b} inside the sum: for two phases it is
   sigma grad c exactly; with more phases each pair contributes with its own sigma.
   The density weight puts the force of a heavy/light interface on the heavy side
   (rho_a / (rho_a + rho_b) ~ 1e-3 for a gas particle at a liquid at ratio 1000).

2. Curvature by the reproducing divergence approximation (Adami 2010 eq. 20):

       kappa_a = (div n^)_a = d sum_b phi_ab (n^_a - s_ab n^_b) . grad_a W_ab V_b
                             / sum_b phi_ab r_ab . grad_a W_ab V_b

   with n^ = grad c / |grad c|, phi_ab = 1 for neighbours with a valid normal (a
   particle with any other-phase neighbour) on a's face of the interface,
   n^_a . s_ab n^_b > 0, 0 otherwise, and s_ab = +1 for the same phase, -1 across the
   interface (b's normal points into a's phase). The face test extends Adami's
   phi_ab (Morris 2000's normal filter) to thin sheets: in a liquid sheet 3-5
   particles thick the rows near one face see the other face's normals, opposed to
   theirs, and without the test a flat sheet gets a spurious curvature ~ 1/dx (measured
   9.3e3 1/m at dx = 0.1 mm on the liquid-sheet case) whose force pinches the sheet.
   A curved face of radius R >= the support radius 3h turns its normal by less than
   90 degrees within the support, so the test drops only the other face. The denominator,
   which is -d for a full kernel support, renormalises the truncated support of the
   valid-normal band. A 2D droplet has kappa = +1/R on its inside particles (div of
   the outward normal) and -1/R on the outside ones (div of the inward normal), whose
   colour gradient also points the other way, so f has one direction across the band.

   The scalar denominator of eq. 20 is exact only where the band's support is
   isotropic, sum_b phi_ab V_b r_ab (x) r_ab gw = -(den / d) I. Off the interface the
   band is cut on one side (the other-phase side beyond the band, the particles whose
   |grad c| fails the reliability test), so the support's second moment along the
   normal is short and den / d underestimates the tangential moment that the
   tangential variation of n^ actually meets: a circle's force integral came out 5-6 %
   high at every R / dx (5.5 / 5.0 / 5.9 % at R / dx = 10 / 10.2 / 13.5, hdx = 1.3;
   the square droplet's Laplace jump +9.5 / 9.4 / 10.0 % at N = 40 / 60 / 80). The
   curvature is therefore the trace of the first-order corrected gradient of n^ (the
   corrected kernel gradient of Bonet & Lok 1999, CMAME 180:97; Randles & Libersky
   1996, CMAME 139:375), over the same phi_ab neighbours as eq. 20:

       kappa_a = tr(M_a B_a^-1),  M_a = sum_b phi_ab V_b (s_ab n^_b - n^_a) (x) grad_a W_ab,
                                  B_a = sum_b phi_ab V_b (x_b - x_a) (x) grad_a W_ab,

   exact for a linear normal field on any support that spans the space, and equal to
   eq. 20 where B_a is isotropic. Where B_a is near singular (det B_a < 1e-3 (tr B_a /
   d)^d, MIN_ISOTROPY) eq. 20's scalar form is kept. Measured: the circle's force
   integral +0.55 / +0.13 / -0.12 % at R / dx = 10 / 10.2 / 13.5; the square droplet's
   jump 1.1 / 0.2 / 0.1 % (vs sigma / R of the end area) at N = 40 / 60 / 80; a flat
   interface still gives kappa = 0 exactly (n^_a - s_ab n^_b = 0).

3. Force per volume f_a = -kappa_a (sigma grad c)_a: it points into a's phase where it
   is convex (a drop's inside particles are pulled inwards), giving the Laplace jump
   sigma kappa. Flat interfaces: n^_a = n^_b (same phase) and n^_b = -n^_a (across), so
   kappa = 0 exactly on a lattice.

References
----------
Brackbill, Kothe & Zemach 1992, JCP 100:335. Hu & Adams 2006, JCP 213:844.
Adami, Hu & Adams 2010, JCP 229:5011 (eqs. 14-20). Bonet & Lok 1999, CMAME 180:97.
Randles & Libersky 1996, CMAME 139:375.
"""

from __future__ import annotations

import math

import numba as nb

from ..kernels import PAIR_FASTMATH, kernel_dw
from ..linalg import sym3_adjugate
from ..neighbours import separation


def make_colour_gradient(kernel_id: int, dim: int):
    DIM, KID = dim, kernel_id
    @nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
    def colour_gradient(x, rho, vol, kind, phase, sigma_pair, nbr, count, h, norm, length,
                        periodic, gradc, sgradc):
        """(grad c)_a and the phase-pair weighted (sigma grad c)_a of fluid particles
        (Adami 2010 eqs. 14-15, see the module docstring). Walls take no part."""
        n = x.shape[0]
        dim = DIM  # a compile-time constant: no work on absent components
        for i in nb.prange(n):
            for k in range(dim):
                gradc[i, k] = 0.0
                sgradc[i, k] = 0.0
            if kind[i] != 0:
                continue
            pi = phase[i]
            c0 = c1 = c2 = 0.0
            s0 = s1 = s2 = 0.0
            va2 = vol[i] * vol[i]
            for jj in range(count[i]):
                j = nbr[i, jj]
                if kind[j] != 0 or phase[j] == pi:
                    continue
                d0, d1, d2 = separation(x, i, j, dim, length, periodic)
                r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                gw = kernel_dw(KID, r, h, norm) / r
                t = (va2 + vol[j] * vol[j]) / vol[i] * gw
                c0 += t * d0
                c1 += t * d1
                c2 += t * d2
                sg = sigma_pair[pi, phase[j]] * rho[i] / (rho[i] + rho[j]) * t
                s0 += sg * d0
                s1 += sg * d1
                s2 += sg * d2
            gradc[i, 0] = c0
            sgradc[i, 0] = s0
            if dim > 1:
                gradc[i, 1] = c1
                sgradc[i, 1] = s1
            if dim > 2:
                gradc[i, 2] = c2
                sgradc[i, 2] = s2

    return colour_gradient


#: below this isotropy det(B) / (tr(B) / d)^d of the band's moment matrix (1 for a full
#: support) the matrix is not inverted and eq. 20's scalar normalisation is kept
MIN_ISOTROPY = 1e-3


@nb.njit(cache=True, inline="always")
def corrected_divergence(dim, num, den, b00, b01, b02, b11, b12, b22,
                         q00, q01, q02, q10, q11, q12, q20, q21, q22):
    """tr(M B^-1), the divergence of n^ that is exact for a linear field on the band
    (Bonet & Lok 1999, Randles & Libersky 1996), with B = sum V_b (x_b - x_a)
    (x) grad_a W (symmetric b<k><l>) and M = sum V_b (n^_b - n^_a) (x) grad_a W
    (q<k><l>); eq. 20's d num / den where B is (near) singular."""
    scalar = dim * num / den
    if dim == 1:
        return scalar
    if dim == 2:
        det = b00 * b11 - b01 * b01
        tr = 0.5 * (b00 + b11)
        if det <= MIN_ISOTROPY * tr * tr:
            return scalar
        # B^-1 = [[b11, -b01], [-b01, b00]] / det; tr(M B^-1) = sum_kl q<k><l> Binv<l><k>
        return (q00 * b11 - q01 * b01 - q10 * b01 + q11 * b00) / det
    c00, c01, c02, c11, c12, c22, det = sym3_adjugate(b00, b01, b02, b11, b12, b22)
    tr = (b00 + b11 + b22) / 3.0
    if det <= MIN_ISOTROPY * tr * tr * tr:
        return scalar
    return (q00 * c00 + q01 * c01 + q02 * c02 + q10 * c01 + q11 * c11 + q12 * c12
            + q20 * c02 + q21 * c12 + q22 * c22) / det


def make_curvature(kernel_id: int, dim: int):
    DIM, KID = dim, kernel_id
    @nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
    def curvature(x, vol, kind, phase, gradc, nbr, count, h, norm, length, periodic, eps,
                  kappa):
        """kappa_a by the reproducing divergence approximation (Adami 2010 eq. 20) with
        the first-order (matrix) kernel-gradient correction of Bonet & Lok 1999 (module
        docstring, :func:`corrected_divergence`); 0 where a has no valid normal,
        |grad c| <= eps / h (Morris 2000's reliability test: an other-phase neighbour at
        the kernel's edge gives a tiny gradient of arbitrary direction)."""
        lim = (eps / h) ** 2
        n = x.shape[0]
        dim = DIM  # a compile-time constant: no work on absent components
        for i in nb.prange(n):
            kappa[i] = 0.0
            if kind[i] != 0:
                continue
            gi = 0.0
            for k in range(dim):
                gi += gradc[i, k] * gradc[i, k]
            if gi <= lim:
                continue
            gi = 1.0 / math.sqrt(gi)
            n0 = gradc[i, 0] * gi
            n1 = gradc[i, 1] * gi if dim > 1 else 0.0
            n2 = gradc[i, 2] * gi if dim > 2 else 0.0
            num = 0.0
            den = 0.0
            # B = sum_b V_b (x_b - x_a) (x) grad_a W_ab (symmetric, b<k><l>) and
            # M = sum_b V_b (s_ab n_b - n_a) (x) grad_a W_ab (q<k><l>) over the valid band
            b00 = b01 = b02 = b11 = b12 = b22 = 0.0
            q00 = q01 = q02 = q10 = q11 = q12 = q20 = q21 = q22 = 0.0
            for jj in range(count[i]):
                j = nbr[i, jj]
                if kind[j] != 0:
                    continue
                gj = 0.0
                for k in range(dim):
                    gj += gradc[j, k] * gradc[j, k]
                if gj <= lim:
                    continue
                gj = 1.0 / math.sqrt(gj)
                if phase[j] != phase[i]:
                    gj = -gj  # b's normal points into a's phase
                # b on another face of the phase (a sheet thinner than two supports):
                # its normal is opposed to a's and says nothing about a's face. The
                # threshold is below zero so that normals perpendicular to round-off
                # (a square drop's corners on a lattice) are kept whatever the sum order
                # (an MPI decomposition or a memory reorder must not flip the test)
                if n0 * gradc[j, 0] * gj + (n1 * gradc[j, 1] * gj if dim > 1 else 0.0) \
                        + (n2 * gradc[j, 2] * gj if dim > 2 else 0.0) < -1e-9:
                    continue
                d0, d1, d2 = separation(x, i, j, dim, length, periodic)
                r2 = d0 * d0 + d1 * d1 + d2 * d2
                gw = kernel_dw(KID, math.sqrt(r2), h, norm) / math.sqrt(r2)
                m0 = n0 - gradc[j, 0] * gj
                m1 = n1 - gradc[j, 1] * gj if dim > 1 else 0.0
                m2 = n2 - gradc[j, 2] * gj if dim > 2 else 0.0
                vg = vol[j] * gw
                num += vg * (m0 * d0 + m1 * d1 + m2 * d2)
                den += vg * r2
                b00 -= vg * d0 * d0
                b01 -= vg * d0 * d1
                b02 -= vg * d0 * d2
                b11 -= vg * d1 * d1
                b12 -= vg * d1 * d2
                b22 -= vg * d2 * d2
                q00 -= vg * m0 * d0
                q01 -= vg * m0 * d1
                q02 -= vg * m0 * d2
                q10 -= vg * m1 * d0
                q11 -= vg * m1 * d1
                q12 -= vg * m1 * d2
                q20 -= vg * m2 * d0
                q21 -= vg * m2 * d1
                q22 -= vg * m2 * d2
            if den != 0.0:
                kappa[i] = corrected_divergence(dim, num, den, b00, b01, b02, b11, b12, b22,
                                                q00, q01, q02, q10, q11, q12, q20, q21, q22)

    return curvature


@nb.njit(cache=True)
def csf_force(kind, kappa, sgradc, fst):
    """f_a = -kappa_a (sigma grad c)_a, the CSF force per volume (eq 5d)."""
    n, dim = sgradc.shape
    for i in range(n):
        for k in range(dim):
            fst[i, k] = -kappa[i] * sgradc[i, k] if kind[i] == 0 else 0.0
