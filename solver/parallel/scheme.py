"""The serial :class:`~solver.scheme.Scheme` evaluated on a rank's owned particles
plus its halo (:mod:`.halo`).

An evaluation: exchange ghosts (all fields and the evaluation velocities), append
them after the owned rows, run the serial passes, refreshing the ghost rows at the
scheme's ``refresh_ghosts`` hooks, then drop the ghosts again. Ghost rows get empty
neighbour lists (``owned_rows``): a pass leaves them at a trivial value, which the
next refresh replaces by the owner's, so no work is spent on them. Owned rows
see exactly the neighbours and neighbour values of a serial run, so they differ from
it only by the order of the floating-point sums (neighbour order follows the memory
layout). Eq 9 is reduced over the owned rows of all ranks (min), so every rank takes
the same dt.
"""

from __future__ import annotations

import time

import numpy as np

from ..config import SolverConfig
from ..particles import Kind, ParticleSet
from ..scheme import Evaluation, Scheme
from .halo import Halo

#: refresh stages that can be skipped when no rank holds that kind of particle (walls
#: are never created during a run; markers and buffers exist wherever boundaries do)
_NEEDS_KIND = {"walls": Kind.WALL}


class DistributedScheme(Scheme):
    def __init__(self, cfg: SolverConfig, comm, slabs_of):
        """``slabs_of()`` returns the current decomposition (it changes on rebalance)."""
        super().__init__(cfg)
        self.comm = comm
        self.slabs_of = slabs_of
        if self.boundaries is not None:
            self.boundaries.comm = comm
        self.halo: Halo | None = None
        self._kinds_present: set[int] | None = None
        #: wall seconds in halo exchanges (ghost build + refreshes, waits included)
        self.halo_s = 0.0
        self.ghost_rows = 0  # summed over evaluations (halo volume)
        self.evaluations = 0

    def owned_rows(self, ps: ParticleSet) -> int:
        return self.halo.n_owned

    def refresh_ghosts(self, stage: str, arrays) -> None:
        kind = _NEEDS_KIND.get(stage)
        if kind is not None and int(kind) not in self._kinds_present:
            return  # no rank has such particles: the pass changed nothing anywhere
        t0 = time.perf_counter()
        self.halo.refresh(arrays)
        self.halo_s += time.perf_counter() - t0

    def summation_density(self, ps: ParticleSet, nl, count=None) -> None:
        """Eq 3 with its ghost refresh overlapped with interior work: first the rows
        other ranks need (boundary rows), post their refresh, then the interior rows
        while the messages travel, then wait. Each pass writes every row, so the
        boundary rows are kept aside and the ghosts received into separate buffers."""
        h = self.halo
        brows = h.boundary_rows
        only_b = np.zeros_like(nl.count)
        only_b[brows] = nl.count[brows]
        super().summation_density(ps, nl, only_b)
        rho_b, vol_b = ps.rho[brows], ps.vol[brows]
        t0 = time.perf_counter()
        reqs = h.start_refresh((ps.rho, ps.vol), staged=True)
        self.halo_s += time.perf_counter() - t0
        interior = nl.count.copy()
        interior[brows] = 0
        super().summation_density(ps, nl, interior)
        ps.rho[brows], ps.vol[brows] = rho_b, vol_b
        t0 = time.perf_counter()
        h.finish_refresh(reqs)
        self.halo_s += time.perf_counter() - t0

    def dt_limits(self, v, a, rho, phase, kind) -> np.ndarray:
        n = self.halo.n_owned  # ghost accelerations are partial sums: not a limit
        return self.comm.allreduce(super().dt_limits(v[:n], a[:n], rho[:n], phase[:n], kind[:n]), "min")

    def evaluate(self, ps: ParticleSet, v_eval: np.ndarray) -> Evaluation:
        t0 = time.perf_counter()
        if self._kinds_present is None:  # kinds are never created from nothing
            mine = np.zeros(4, np.int64)
            mine[np.unique(ps.kind)] = 1
            self._kinds_present = set(np.nonzero(self.comm.allreduce(mine, "max"))[0].tolist())
        n0 = ps.n
        self.halo = Halo(self.comm, self.slabs_of(), self.radius, ps, v_eval)
        self.ghost_rows += self.halo.n_ghosts
        self.evaluations += 1
        v_ext = self.halo.attach(ps, v_eval)
        self.halo_s += time.perf_counter() - t0
        try:
            ev = super().evaluate(ps, v_ext)
        finally:
            self.halo.detach(ps)
            self.halo = None
        v_eval[:] = v_ext[:n0]  # buffers took their markers' velocities
        owned_pairs = int(ev.nl.count[:n0].sum())
        self.pairs_per_eval = self.pairs_per_eval // max(ev.nl.n_pairs, 1) * owned_pairs
        # the neighbour list stays that of the extended (owned + ghost) rows
        return Evaluation(ev.nl, ev.dt_limits, ev.gradc[:n0], ev.gradv[:n0],
                          None if ev.escaped is None else ev.escaped[:n0])
