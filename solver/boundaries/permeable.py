"""Permeable boundaries after Braun et al. (2015) as the paper describes them (Fig 2):

- markers (kind 3): stationary virtual particles on the boundary plane, with the
  normal pointing into the domain; they prescribe the imposed quantities (inlet
  velocity profile, outlet pressure) and record the others from the fluid by Shepard
  interpolation. They are nobody's neighbour (``passive`` in the neighbour search).
- buffer particles (kind 2) in layers of thickness >= R behind the markers take the
  velocity and pressure of their marker (``marker_id``), with the density of their own
  phase at that pressure, are convected, and get no source terms.
  Inlet: a buffer crossing the marker plane becomes fluid and a new buffer (new id)
  is created one buffer thickness upstream. Outlet: fluid crossing becomes buffer,
  deleted once R beyond the markers.

Damping of pressure waves (Braun 2015's method is not published in detail): the
characteristic non-reflecting treatment of Lastiwka, Basa & Quinlan (2009, IJNMF
61:709) with time-averaged references as in the hybrid outlet of Negi, Ramachandran &
Haftu (2020, CMAME): along the flow direction, the wave leaving the domain is
extrapolated from the fluid and the entering one set to zero,

    inlet  (flow along n):  J3 = -rho c (u_n - u_ref) + (p - p_ref),
                            u_n = u_ref - J3 / (2 rho c),   p = p_ref + J3 / 2
    outlet (flow along -n): J2 = rho c (u' - u'_ref) + (p - p_out),  u' = -u.n,
                            u' = u'_ref + J2 / (2 rho c),   p = p_out + J2 / 2

p_ref (inlet) and u'_ref (outlet) are exponential time averages of the recorded
state over ``damping_time``; so the inlet velocity and the outlet pressure are
corrected by the outgoing wave (the paper: "inlets and outlets velocities are
corrected to damp pressure waves"), while their means stay the imposed ones.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from scipy.spatial import cKDTree

from ..config import PermeablePatch
from ..kernels import kernel_w
from ..neighbours import min_image
from ..parallel.comm import SerialComm
from ..particles import Kind, ParticleSet
from ..ramps import ramp_factor
from ..terms.eos import apply_inverse_eos

INLET, OUTLET = 0, 1


@nb.njit(cache=True)
def _record(markers, x, v, p, kind, nbr, count, h, norm, length, periodic, kid, out_v, out_p, out_sw):
    """Shepard interpolation of fluid v, p at each marker row; ``kid`` the kernel's number
    (a dispatcher argument would make Numba's cache miss in every process: kernels.kernel_w)."""
    dim = x.shape[1]
    for q in range(markers.size):
        i = markers[q]
        sw = 0.0
        sp = 0.0
        for k in range(dim):
            out_v[q, k] = 0.0
        for jj in range(count[i]):
            j = nbr[i, jj]
            if kind[j] != 0:
                continue
            r2 = 0.0
            for k in range(dim):
                d = min_image(x[i, k] - x[j, k], k, length, periodic)
                r2 += d * d
            wij = kernel_w(kid, math.sqrt(r2), h, norm)
            sw += wij
            sp += p[j] * wij
            for k in range(dim):
                out_v[q, k] += v[j, k] * wij
        out_sw[q] = sw
        if sw > 0.0:
            out_p[q] = sp / sw
            for k in range(dim):
                out_v[q, k] /= sw


class PermeableBoundaries:
    """Markers and buffers of every permeable patch of a run."""

    def __init__(self, patches: tuple[PermeablePatch, ...], dim: int, dx: float, radius: float,
                 phases, kernel_id: int, h: float, norm: float):
        self.patches = patches
        self.dim, self.dx, self.radius = dim, dx, radius
        self.layers = int(math.ceil(radius / dx - 1e-9))
        self.phases = phases
        self.kernel_id, self.h, self.norm = kernel_id, h, norm
        self.dt = 0.0
        self.time = 0.0  # of the evaluation (set by the scheme): inlet ramps
        self._trees: dict[int, tuple[cKDTree, np.ndarray]] = {}
        self.comm = SerialComm()  # a distributed run sets its communicator (solver.parallel)

    # -- topology: crossings, creation, deletion (before an evaluation) ------------
    def _signed(self, ps: ParticleSet, pt: PermeablePatch) -> np.ndarray:
        return pt.sign * (ps.x[:, pt.axis] - pt.position)

    def index_markers(self, ps: ParticleSet) -> None:
        """Index every patch's markers (which never move, appear or vanish) in id
        order, so the nearest-marker choice does not depend on the memory layout.
        Built on first use from ``ps``; a distributed run calls it with the full set,
        as one rank holds only some markers (solver.parallel)."""
        for ip, pt in enumerate(self.patches):
            mk = np.nonzero((ps.kind == Kind.MARKER) & (ps.extra["patch"] == ip))[0]
            mk = mk[np.argsort(ps.id[mk])]
            self._trees[ip] = (cKDTree(np.delete(ps.x[mk], pt.axis, axis=1)), ps.id[mk].copy())

    def _marker_tree(self, ps: ParticleSet, ip: int):
        if ip not in self._trees:
            self.index_markers(ps)
        return self._trees[ip]

    def constrain_buffers(self, ps: ParticleSet, dt: float) -> None:
        """Buffers are convected along their patch normal only: the drift of the
        integrator moved them by dt v, so take back the tangential part (a swirling
        buffer would otherwise leave its layer sideways, into the walls)."""
        buf = np.nonzero(ps.kind == Kind.BUFFER)[0]
        if buf.size == 0:
            return
        patch = ps.extra["patch"][buf]
        for ip, pt in enumerate(self.patches):
            rows = buf[patch == ip]
            for k in range(self.dim):
                if k != pt.axis:
                    ps.x[rows, k] -= dt * ps.v[rows, k]

    def update_topology(self, ps: ParticleSet) -> dict:
        """Convert, create and delete particles in place; returns the fluid mass that
        entered (> 0) or left (< 0) through each patch in this step."""
        flux = {}
        patch = ps.extra["patch"]
        keep = np.ones(ps.n, bool)
        new_buffers = {}
        for ip, pt in enumerate(self.patches):
            s = self._signed(ps, pt)
            mine = patch == ip
            flux[pt.name] = 0.0
            if pt.kind == INLET:
                cross = mine & (ps.kind == Kind.BUFFER) & (s > 0.0)
                if cross.any():
                    idx = np.nonzero(cross)[0]
                    # only the inlet's own buffers are replaced; a fluid particle that
                    # flowed back (recycle = 0) just re-enters
                    own = idx[ps.extra["recycle"][idx] == 1]
                    shift = np.zeros(self.dim)
                    shift[pt.axis] = -pt.sign * self.layers * self.dx
                    nb_ = ps.take(own)
                    nb_.x += shift
                    new_buffers[ip] = nb_
                    ps.kind[idx] = Kind.FLUID
                    patch[idx] = -1
                    ps.extra["marker_id"][idx] = -1
                    ps.extra["recycle"][idx] = 0
                    flux[pt.name] += float(ps.m[idx].sum())
            # fluid leaving through the plane (outflow, or backflow through an inlet)
            # becomes a buffer of the nearest marker
            leave = (ps.kind == Kind.FLUID) & (s < 0.0) & self._in_region(ps, pt)
            if leave.any():
                tree, ids = self._marker_tree(ps, ip)
                idx = np.nonzero(leave)[0]
                _, q = tree.query(np.delete(ps.x[idx], pt.axis, axis=1))
                ps.kind[idx] = Kind.BUFFER
                patch[idx] = ip
                ps.extra["marker_id"][idx] = ids[q]
                ps.extra["recycle"][idx] = 0
                flux[pt.name] -= float(ps.m[idx].sum())
            # buffers beyond the buffer layer are deleted (an inlet's own buffers are
            # recycled upstream, so only backflow reaches that far there)
            gone = mine & (ps.kind == Kind.BUFFER) & (s < -(self.radius + (self.dx if pt.kind == INLET else 0.0)))
            keep &= ~gone
        if not keep.all():
            ps.reorder(np.nonzero(keep)[0])
        self.append_buffers(ps, new_buffers)
        return flux

    def append_buffers(self, ps: ParticleSet, parts: dict[int, ParticleSet]) -> None:
        """Append the new buffers ``parts[patch]`` (copies of their parents, parent ids)
        with ids from the run's counter in (patch, parent id) order: the same ids
        whatever the memory layout or the number of ranks, whose parents' ids are
        gathered here (a collective call: every rank makes it every step)."""
        gathered = self.comm.allgather({ip: nb_.id for ip, nb_ in parts.items()})
        base = ps.next_id
        for ip in range(len(self.patches)):
            everyone = np.sort(np.concatenate([g[ip] for g in gathered if ip in g] + [np.empty(0, np.int64)]))
            if ip in parts:
                nb_ = parts[ip].take(np.argsort(parts[ip].id))
                ids = base + np.searchsorted(everyone, nb_.id)
                ps.append(nb_)
                ps.id[ps.n - nb_.n:] = ids
            base += everyone.size
        ps.next_id = base

    def _in_region(self, ps, pt) -> np.ndarray:
        """Rows within the patch's face, widened by dx: a particle at the rim of the face
        (beside its wall) that crosses the plane still becomes a buffer. One dx keeps
        the faces of concentric patches on one plane apart (walls of 2 dx or more)."""
        lo, hi = np.asarray(pt.region_lo) - self.dx, np.asarray(pt.region_hi) + self.dx
        inside = np.ones(ps.n, bool)
        for k in range(self.dim):
            if k != pt.axis:
                inside &= (ps.x[:, k] >= lo[k]) & (ps.x[:, k] <= hi[k])
        if pt.r_out is not None:
            rel = ps.x - np.asarray(pt.centre)
            rel[:, pt.axis] = 0.0
            r = np.sqrt((rel**2).sum(1))
            inside &= (r >= pt.r_in - self.dx) & (r <= pt.r_out + self.dx)
        return inside

    # -- state: markers record, buffers take their marker's state (in an evaluation) --
    def impose(self, ps: ParticleSet, nl, v_eval: np.ndarray, box, sync=None) -> None:
        """Markers record the fluid and set the imposed state; then buffers copy their
        marker's. ``sync(arrays)`` (a distributed run's halo refresh) runs in between,
        so a buffer whose marker is a ghost copies the owner's new marker state."""
        ph = self.phases
        mk = np.nonzero(ps.kind == Kind.MARKER)[0]
        if mk.size == 0:
            if sync is not None:  # collective: the other ranks refresh their markers
                sync((ps.v, ps.p, ps.rho))
            return
        rec_v = np.zeros((mk.size, self.dim))
        rec_p = np.zeros(mk.size)
        sw = np.zeros(mk.size)
        _record(mk, ps.x, v_eval, ps.p, ps.kind, nl.nbr, nl.count, self.h, self.norm,
                box.length, box.periodic, self.kernel_id, rec_v, rec_p, sw)
        patch = ps.extra["patch"][mk]
        u_imp, p_ref, u_ref = ps.extra["u_imposed"], ps.extra["p_ref"], ps.extra["u_ref"]
        for ip, pt in enumerate(self.patches):
            relax = min(1.0, self.dt / pt.damping_time) if self.dt > 0 else 0.0
            sel = patch == ip
            rows = mk[sel]
            k = pt.phase
            rho0, c = ph.rho0[k], ph.c[k]
            n = np.zeros(self.dim)
            n[pt.axis] = pt.sign
            has = sw[sel] > 0
            vf, pf = rec_v[sel], rec_p[sel]
            if pt.kind == INLET:
                pr = p_ref[rows]
                pr[has] += relax * (pf[has] - pr[has])
                p_ref[rows] = pr
                u0 = u_imp[rows] * ramp_factor(self.time, pt.ramp)
                J3 = np.where(has, -rho0 * c * (vf @ n - u0 @ n) + (pf - pr), 0.0)
                ps.v[rows] = u0 - np.outer(J3 / (2 * rho0 * c), n)
                ps.p[rows] = pr + 0.5 * J3
            else:
                ur = u_ref[rows]
                ur[has] += relax * (vf[has] - ur[has])
                u_ref[rows] = ur
                up_f, up_r = -(vf @ n), -(ur @ n)
                J2 = np.where(has, rho0 * c * (up_f - up_r) + (pf - pt.pressure), 0.0)
                up = up_r + J2 / (2 * rho0 * c)
                tang = np.where(has[:, None], vf - np.outer(vf @ n, n), ur - np.outer(ur @ n, n))
                ps.v[rows] = tang - np.outer(up, n)
                ps.p[rows] = pt.pressure + 0.5 * J2
        # a marker carries its patch's phase
        apply_inverse_eos(mk, ps.p, ps.phase, ph.rho0, ph.c, ph.gamma, ph.p_back, ps.rho)
        if sync is not None:
            sync((ps.v, ps.p, ps.rho))
        # buffers take their marker's velocity and pressure, and their density from that
        # pressure through their own phase's EOS: a liquid particle leaving by a gas
        # outlet that took the marker's gas density got a volume m / rho ~ 100 times its
        # own (93,000 x where the gas EOS clipped), and its pressure force blew the tiny
        # nozzle up when its sheet reached the outlet (measured, 120 us)
        buf = np.nonzero(ps.kind == Kind.BUFFER)[0]
        if buf.size:
            order = np.argsort(ps.id[mk])
            pos = np.searchsorted(ps.id[mk][order], ps.extra["marker_id"][buf])
            src = mk[order][np.clip(pos, 0, mk.size - 1)]
            ps.v[buf] = ps.v[src]
            ps.p[buf] = ps.p[src]
            apply_inverse_eos(buf, ps.p, ps.phase, ph.rho0, ph.c, ph.gamma, ph.p_back, ps.rho)
            ps.vol[buf] = ps.m[buf] / ps.rho[buf]
            v_eval[buf] = ps.v[buf]
