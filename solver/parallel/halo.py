"""Halo (ghost) particles of one evaluation (paper section 3; Braun et al. 2016).

Every rank sends to every other rank copies of its particles within ``width`` = R
(the kernel support) of that rank's particles along the decomposition axis, periodic
images included, so every owned particle sees all its neighbours. Markers, buffers
and walls are ghosts like fluid (walls take part in sums, markers record from the
fluid, buffers take their marker's state).

The first exchange carries every field; between the passes of the evaluation
:meth:`Halo.refresh` updates only the fields a pass changed from neighbour sums
(e.g. rho, vol after the summation density, wall p after Adami's eq 27), because a
ghost's own neighbourhood is incomplete and its local value would be wrong.
"""

from __future__ import annotations

import numpy as np

from ..particles import ParticleSet
from .decomposition import Slabs
from .exchange import exchange_rows, post, resize_rows, wait


class Halo:
    def __init__(self, comm, slabs: Slabs, width: float, ps: ParticleSet, v_eval: np.ndarray):
        self.comm = comm
        self.n_owned = ps.n
        coord = ps.x[:, slabs.axis]
        extents = comm.allgather(slabs.extent(comm.rank, coord))
        self.send_rows: dict[int, np.ndarray] = {}
        for q, ext in enumerate(extents):
            if q == comm.rank or ext is None:
                continue
            rows = np.nonzero(slabs.distance(coord, ext) <= width)[0]
            if rows.size:
                self.send_rows[q] = rows
        self.blocks = exchange_rows(comm, ps, self.send_rows, also={"v_eval": v_eval})
        # ghost rows of each source rank in the extended arrays: [start, stop)
        self.recv_slices, start = {}, self.n_owned
        for q, blk in self.blocks.items():
            self.recv_slices[q] = slice(start, start + len(blk["id"]))
            start += len(blk["id"])
        self.n_ghosts = start - self.n_owned
        self._keep: dict = {}  # send buffers of the refresh in flight
        self._staged = None

    def attach(self, ps: ParticleSet, v_eval: np.ndarray) -> np.ndarray:
        """Append the ghosts to ``ps`` (rows n_owned:) and return v_eval extended."""
        blocks = list(self.blocks.values())
        resize_rows(ps, slice(None), blocks)
        return np.ascontiguousarray(np.concatenate([v_eval] + [b["v_eval"] for b in blocks]))

    def detach(self, ps: ParticleSet) -> None:
        resize_rows(ps, slice(0, self.n_owned), [])

    @property
    def boundary_rows(self) -> np.ndarray:
        """Owned rows some other rank holds as ghosts (within R of its slab)."""
        rows = list(self.send_rows.values())
        return np.unique(np.concatenate(rows)) if rows else np.zeros(0, np.int64)

    def start_refresh(self, arrays, staged: bool = False) -> list:
        """Post the update of the ghost rows of ``arrays`` (extended arrays, first axis
        n_owned + n_ghosts) from their owners; returns the requests. The send rows are
        copied at posting, so the caller may overwrite them at once. ``staged``: receive
        into separate buffers (the caller may write the ghost rows while the messages
        travel), copied in by :meth:`finish_refresh`."""
        for a in arrays:
            if not a.flags.c_contiguous:
                raise ValueError("halo refresh needs C-contiguous arrays (received in place)")
        sends = {q: [a[rows] for a in arrays] for q, rows in self.send_rows.items()}
        if staged:
            recvs = {q: [np.empty_like(a[sl]) for a in arrays] for q, sl in self.recv_slices.items()}
        else:
            recvs = {q: [a[sl] for a in arrays] for q, sl in self.recv_slices.items()}
        reqs = post(self.comm, sends, recvs)
        self._keep = sends  # send buffers must live until the requests complete
        self._staged = (arrays, recvs) if staged else None
        return reqs

    def finish_refresh(self, reqs) -> None:
        wait(self.comm, reqs)
        if self._staged is not None:
            arrays, recvs = self._staged
            for q, sl in self.recv_slices.items():
                for a, buf in zip(arrays, recvs[q]):
                    a[sl] = buf
            self._staged = None

    def refresh(self, arrays) -> None:
        self.finish_refresh(self.start_refresh(arrays))
