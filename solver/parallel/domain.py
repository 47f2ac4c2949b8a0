"""What the run loop sees of the decomposition: distribution of the initial (or
restarted) particles, migration and rebalancing, reductions, and gathered output.

With one rank (:class:`~.comm.SerialComm`) every method is the identity, the scheme
is the serial one and files are written in memory order exactly as before. With more,
rank 0 gathers the particles, sorts them by id and writes the same run directory and
file layout (docs/data-format.md) atomically, so a run directory does not depend on
the rank count and any rank count can restart it.
"""

from __future__ import annotations

import time

import numpy as np

from ..config import SolverConfig
from ..io import write_checkpoint, write_snapshot
from ..particles import CORE_FIELDS, Kind, ParticleSet
from ..scheme import Scheme
from .comm import world
from .decomposition import BINS_PER_RANK, IMBALANCE, Slabs, balanced_cuts, decomposition_axis, histogram
from .exchange import field_names, get_field
from .migrate import migrate


class Domain:
    def __init__(self, cfg: SolverConfig, comm=None):
        self.cfg = cfg
        self.comm = world() if comm is None else comm
        self.size, self.rank = self.comm.size, self.comm.rank
        self.is_root = self.rank == 0
        self.axis = decomposition_axis(cfg.box)
        self.slabs: Slabs | None = None
        self.migrate_s = 0.0
        self.rebalances = 0

    @property
    def parallel(self) -> bool:
        return self.size > 1

    def make_scheme(self) -> Scheme:
        if not self.parallel:
            return Scheme(self.cfg)
        from .scheme import DistributedScheme
        return DistributedScheme(self.cfg, self.comm, lambda: self.slabs)

    # -- particles --------------------------------------------------------------
    def _cut(self, coord: np.ndarray, reduce) -> Slabs:
        """Slabs balanced for the coordinates ``coord`` (a rank's, with ``reduce``
        summing over ranks; or the full set's with the identity)."""
        box, k = self.cfg.box, self.axis
        if box.periodic[k]:
            lo, hi = float(box.lo[k]), float(box.hi[k])
        else:  # particles may have left the box along a free axis
            lo = -reduce(-min(float(box.lo[k]), float(coord.min()) if coord.size else np.inf), "max")
            hi = reduce(max(float(box.hi[k]), float(coord.max()) if coord.size else -np.inf), "max")
        counts = reduce(histogram(coord, BINS_PER_RANK * self.size, lo, hi), "sum")
        return Slabs(box, k, balanced_cuts(counts, lo, hi, self.size))

    def distribute(self, ps: ParticleSet, scheme: Scheme) -> ParticleSet:
        """This rank's part of the full set ``ps`` (every rank holds the same full set
        once: built from the scene or read from a checkpoint)."""
        if not self.parallel:
            return ps
        if scheme.boundaries is not None:
            scheme.boundaries.index_markers(ps)  # markers of all ranks
        self.slabs = self._cut(ps.x[:, self.axis], lambda v, op: v)
        return ps.take(np.nonzero(self.slabs.owner(ps.x) == self.rank)[0])

    def migrate(self, ps: ParticleSet, rebalance: bool) -> None:
        """Particles to the owners of their positions; with ``rebalance``, first move
        the cuts if the largest slab exceeds the mean by more than IMBALANCE."""
        if not self.parallel:
            return
        t0 = time.perf_counter()
        if rebalance:
            counts = np.asarray(self.comm.allgather(ps.n))
            if counts.max() > IMBALANCE * max(counts.mean(), 1.0):
                self.slabs = self._cut(ps.x[:, self.axis], self.comm.allreduce)
                self.rebalances += 1
        migrate(self.comm, ps, self.slabs)
        self.migrate_s += time.perf_counter() - t0

    def gather(self, ps: ParticleSet) -> ParticleSet | None:
        """The full set on rank 0 (sorted by id when distributed), None elsewhere."""
        if not self.parallel:
            return ps
        parts = self.comm.gather({n: get_field(ps, n) for n in field_names(ps)})
        if not self.is_root:
            return None
        cat = {n: np.concatenate([p[n] for p in parts]) for n in parts[0]}
        order = np.argsort(cat["id"], kind="stable")
        cat = {n: a[order] for n, a in cat.items()}
        extra = {n: cat.pop(n) for n in list(cat) if n not in CORE_FIELDS}
        return ParticleSet(dim=ps.dim, next_id=ps.next_id, extra=extra, **cat)

    def write_snapshot(self, path, ps: ParticleSet, **kw) -> None:
        full = self.gather(ps)
        if self.is_root:
            write_snapshot(path, full, **kw)

    def write_checkpoint(self, path, ps: ParticleSet, state: dict) -> None:
        full = self.gather(ps)
        if self.is_root:
            write_checkpoint(path, full, state)

    # -- reductions ---------------------------------------------------------------
    def total(self, value):
        return self.comm.allreduce(value, "sum")

    def sum_values(self, d: dict) -> dict:
        """Element-wise sum over ranks of a dict of floats (same keys on every rank)."""
        if not self.parallel or not d:
            return d
        keys = sorted(d)
        tot = self.comm.allreduce(np.array([d[k] for k in keys], float), "sum")
        return dict(zip(keys, tot.tolist()))

    def first_message(self, msg: str | None) -> str | None:
        """The first rank's non-None message, on every rank (all stop together)."""
        if not self.parallel:
            return msg
        for rank, m in enumerate(self.comm.allgather(msg)):
            if m is not None:
                return m if rank == 0 else f"rank {rank}: {m}"
        return None



def fluid_summary(ps: ParticleSet, comm) -> tuple[float, float, float, float]:
    """max |v|, min and max rho (0, 0 without fluid) and the mass of the fluid, over
    the ranks of ``comm``."""
    fl = ps.kind == Kind.FLUID
    loc = np.array([np.sqrt((ps.v[fl] ** 2).sum(1).max()) if fl.any() else 0.0,
                    -ps.rho[fl].min() if fl.any() else -np.inf,
                    ps.rho[fl].max() if fl.any() else -np.inf])
    mx = comm.allreduce(loc, "max")
    mass = comm.allreduce(ps.total_mass(), "sum")
    if not np.isfinite(mx[2]):
        return float(mx[0]), 0.0, 0.0, mass
    return float(mx[0]), float(-mx[1]), float(mx[2]), mass
