"""Particle rows in messages: packing, and the non-blocking exchange between ranks.

Every exchange posts all its ``Irecv`` and ``Isend`` at once (one message per field
and partner, raw bytes of contiguous numpy arrays) and returns the requests, so the
messages of all partners travel concurrently and no send order can deadlock; the
caller waits when it needs the data (:func:`wait`).
"""

from __future__ import annotations

import numpy as np

from ..particles import CORE_FIELDS, ParticleSet


def field_names(ps: ParticleSet) -> list[str]:
    """The per-particle arrays that travel with a particle, in a fixed order (core,
    then extra by name, so all ranks agree)."""
    return list(CORE_FIELDS) + sorted(ps.extra)


def get_field(ps: ParticleSet, name: str) -> np.ndarray:
    return getattr(ps, name) if name in CORE_FIELDS else ps.extra[name]


def set_field(ps: ParticleSet, name: str, arr: np.ndarray) -> None:
    if name in CORE_FIELDS:
        setattr(ps, name, arr)
    else:
        ps.extra[name] = arr


def resize_rows(ps: ParticleSet, keep: np.ndarray | slice, added: list[dict[str, np.ndarray]]) -> None:
    """In place: keep the rows ``keep`` and append the received row blocks ``added``
    (ids unchanged, unlike ParticleSet.append which numbers new particles)."""
    for name in field_names(ps):
        arr = get_field(ps, name)
        parts = [arr[keep]] + [blk[name] for blk in added]
        set_field(ps, name, np.ascontiguousarray(np.concatenate(parts)) if len(parts) > 1 else
                  np.ascontiguousarray(parts[0]))


def _bytes(arr: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(arr).reshape(-1).view(np.uint8)


def post(comm, sends: dict[int, list[np.ndarray]], recvs: dict[int, list[np.ndarray]]) -> list:
    """Start the exchange: ``sends[q]`` (arrays) go to rank q, ``recvs[q]`` (arrays
    of the right shapes, filled in place) come from rank q; the k-th array of a pair
    carries tag k. Returns the requests (keep the arrays alive until :func:`wait`)."""
    MPI, c = comm.MPI, comm.comm
    reqs = []
    for q, arrs in recvs.items():
        for k, a in enumerate(arrs):
            reqs.append(c.Irecv([_bytes(a), MPI.BYTE], source=q, tag=k))
    for q, arrs in sends.items():
        for k, a in enumerate(arrs):
            reqs.append(c.Isend([_bytes(a), MPI.BYTE], dest=q, tag=k))
    return reqs


def wait(comm, reqs: list) -> None:
    comm.MPI.Request.Waitall(reqs)


def exchange_rows(comm, ps: ParticleSet, send_rows: dict[int, np.ndarray],
                  also: dict[str, np.ndarray] | None = None) -> dict[int, dict[str, np.ndarray]]:
    """Send the rows ``send_rows[q]`` of every particle field (and of the arrays in
    ``also``, e.g. the velocities of an evaluation) to rank q; returns the blocks
    received, by source rank in rank order. Counts go first (one alltoall)."""
    names = field_names(ps)
    arrays = {n: get_field(ps, n) for n in names} | (also or {})
    counts_out = [len(send_rows.get(q, ())) for q in range(comm.size)]
    counts_in = comm.comm.alltoall(counts_out)
    sends = {q: [arrays[n][rows] for n in arrays] for q, rows in send_rows.items() if len(rows)}
    blocks = {q: {n: np.empty((cnt,) + a.shape[1:], a.dtype) for n, a in arrays.items()}
              for q, cnt in enumerate(counts_in) if cnt and q != comm.rank}
    wait(comm, post(comm, sends, {q: list(b.values()) for q, b in blocks.items()}))
    return dict(sorted(blocks.items()))
