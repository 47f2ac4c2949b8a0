"""Solid walls: layers of wall particles (thickness >= R) that complete the kernel
support, with the generalized wall boundary condition of Adami, Hu & Adams (2012),
JCP 231:7057, eqs. 22-28:

    p_w  = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ] / sum_f W_wf   (eq. 27)
    rho_w from p_w through the EOS of the wall particle's phase (eq 7 inverted),
    u~_w = 2 u_w - sum_f u_f W_wf / sum_f W_wf                                   (eq. 22-23)

u~_w is the virtual wall velocity of the no-slip condition (the Takeda/Morris idea,
paper Fig 3: extrapolated from the fluid so the shear stress decelerates near-wall
fluid, also for walls moving at u_w); it enters the viscous term only. Slip walls
(zero tangential stress) take no part in the viscous term.

Own side only: a wall particle with a normal n_w (into the fluid, from the CAD: the
lattice's nearest wall face) sums only over fluid with (x_f - x_w) . n_w > 0. A wall
thinner than the support R (the 2-dx walls between the ducts of the tiny nozzle, every
lip tip) has fluid on both faces; without the test its particles average the liquid's
pressure on one face with the gas's on the other, and a gas-phase wall inverting a
liquid pressure through the gas EOS gets rho ~ 100 rho_gas (measured on the tiny
nozzle: the liquid then broke through the wall at 64 us). This is the half-space that
a mirrored ghost of the fixed-ghost methods (Marrone et al. 2011, CMAME 200:1526; the
mDBC of English et al. 2022) samples. Walls without a normal (n_w = 0, box lattices)
sum over all fluid neighbours, as in Adami 2012. The other half lives in the force pass
(solver.scheme): fluid behind a wall particle's face takes it at its own pressure and
without shear, since that particle's state belongs to the other face. Without it the
liquid beside the tiny nozzle's 2-dx walls felt the lower pressure of the swirling gas
behind them through the back row and crept into the wall (1 m/s, measured).
"""

import math

import numba as nb

from ..kernels import PAIR_FASTMATH, kernel_w
from ..neighbours import separation
from .eos import eos_density


def make_wall_state(kernel_id: int, dim: int):
    DIM, KID = dim, kernel_id
    @nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
    def wall_state(x, v, rho, p, m, vol, kind, phase, nrm, nbr, count, h, norm, length, periodic,
                   g, rho0, c, gamma, p_back, v_visc):
        """Fill p, rho, vol of wall particles (kind 1) by eq. 27 and their virtual
        no-slip velocity ``v_visc`` (eq. 22) from the fluid on their own side (``nrm``,
        zero rows: all fluid); other rows of v_visc copy v."""
        n = x.shape[0]
        dim = DIM  # a compile-time constant: no work on absent components
        for i in nb.prange(n):
            for k in range(dim):
                v_visc[i, k] = v[i, k]
            if kind[i] != 1:
                continue
            sw = 0.0
            sp = 0.0
            u0 = 0.0
            u1 = 0.0
            u2 = 0.0
            for jj in range(count[i]):
                j = nbr[i, jj]
                if kind[j] != 0:
                    continue
                d0, d1, d2 = separation(x, i, j, dim, length, periodic)
                side = d0 * nrm[i, 0]
                if dim > 1:
                    side += d1 * nrm[i, 1]
                if dim > 2:
                    side += d2 * nrm[i, 2]
                if side > 0.0:  # (x_j - x_i) . n_i < 0: the other face
                    continue
                wij = kernel_w(KID, math.sqrt(d0 * d0 + d1 * d1 + d2 * d2), h, norm)
                gr = g[0] * d0
                if dim > 1:
                    gr += g[1] * d1
                if dim > 2:
                    gr += g[2] * d2
                sw += wij
                sp += (p[j] + rho[j] * gr) * wij
                u0 += v[j, 0] * wij
                if dim > 1:
                    u1 += v[j, 1] * wij
                if dim > 2:
                    u2 += v[j, 2] * wij
            k_ = phase[i]
            if sw > 0.0:
                p[i] = sp / sw
                v_visc[i, 0] = 2.0 * v[i, 0] - u0 / sw
                if dim > 1:
                    v_visc[i, 1] = 2.0 * v[i, 1] - u1 / sw
                if dim > 2:
                    v_visc[i, 2] = 2.0 * v[i, 2] - u2 / sw
            else:
                p[i] = p_back[k_]
            rho[i] = eos_density(p[i], rho0[k_], c[k_], gamma[k_], p_back[k_])
            vol[i] = m[i] / rho[i]

    return wall_state


@nb.njit(cache=True)
def escaped_through_walls(x, kind, nrm, nbr, count, n_rows, radius, length, periodic, out):
    """out[a] = True for a fluid particle that has gone through a wall: no fluid neighbour
    at all, and behind the wall as its wall neighbours see it, i.e. the kernel-weighted
    mean of (x_a - x_w) . n_w over the wall neighbours with a normal (terms above) is
    negative, with the Wendland C2 weight (1 - q)^4 (1 + 4q), q = r / radius (Wendland
    1995). Such a particle belongs to no continuum: its summation density falls with its
    support and its pressure turns tensile (the tiny nozzle: a gas particle of the swirling
    stream, through the cavity's 3-dx slip wall at 166 us, then 51 % below rho0). A lone
    fluid particle in front of a wall (a free-surface splash) is kept.

    A weighted mean, not "behind every wall neighbour": the wall beside an outlet buffer
    takes its normals from the nearest wall face, the wall patch's end edge, so they point
    back at that edge, and a particle through the wall next to it stays in front of a few
    of them (the tiny nozzle from the dithered start: 3 of 45, at r = 3.07 mm beyond the
    3.05-mm shell, 0.1 mm below the outlet; the run then stopped at -51 % density)."""
    dim = x.shape[1]
    for i in range(n_rows):
        out[i] = False
        if kind[i] != 0:
            continue
        walls = 0
        side = 0.0
        ok = True
        for jj in range(count[i]):
            j = nbr[i, jj]
            if kind[j] == 0:
                ok = False
                break
            if kind[j] == 1:
                d0, d1, d2 = separation(x, i, j, dim, length, periodic)
                sd = d0 * nrm[j, 0]
                nn = nrm[j, 0] * nrm[j, 0]
                if dim > 1:
                    sd += d1 * nrm[j, 1]
                    nn += nrm[j, 1] * nrm[j, 1]
                if dim > 2:
                    sd += d2 * nrm[j, 2]
                    nn += nrm[j, 2] * nrm[j, 2]
                if nn > 0.0:
                    q = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) / radius
                    if q < 1.0:
                        walls += 1
                        side += (1.0 - q) ** 4 * (1.0 + 4.0 * q) * sd
        out[i] = ok and walls > 0 and side < 0.0
