"""The particle container: one structure of arrays shared by every stage.

The same field names are used in memory, in the HDF5 snapshots (``solver.io``) and,
later, across MPI ranks. ``id`` is int64 and unique for the life of a run: new
particles (inflow) take ids from ``next_id`` and ids are never reused, which the
fragmentation tree and the FTLE rely on.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np


class Kind(IntEnum):
    """Particle kinds of the data layout (stored as int8 ``kind``)."""

    FLUID = 0
    WALL = 1
    BUFFER = 2
    MARKER = 3


#: name -> (dtype, is_vector). Vectors have shape (N, dim); scalars (N,).
CORE_FIELDS: dict[str, tuple[type, bool]] = {
    "id": (np.int64, False),
    "x": (np.float64, True),
    "v": (np.float64, True),
    "rho": (np.float64, False),
    "p": (np.float64, False),
    "m": (np.float64, False),
    "vol": (np.float64, False),
    "phase": (np.int8, False),
    "kind": (np.int8, False),
}

#: Units stored as HDF5 attributes of each dataset.
UNITS = {"id": "1", "x": "m", "v": "m/s", "rho": "kg/m^3", "p": "Pa", "m": "kg",
         "vol": "m^3", "phase": "1", "kind": "1", "a": "m/s^2"}


@dataclass
class ParticleSet:
    """Structure of arrays for N particles in ``dim`` dimensions.

    ``extra`` holds further per-particle arrays (first axis N) that travel with the
    particles when they are reordered, added or removed, e.g. the integrator's
    accelerations ``a`` or the CAD patch ``group``.
    """

    dim: int
    id: np.ndarray
    x: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    m: np.ndarray
    vol: np.ndarray
    phase: np.ndarray
    kind: np.ndarray
    next_id: int = 0
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.dim not in (1, 2, 3):
            raise ValueError(f"dim must be 1, 2 or 3, got {self.dim}")
        n = len(self.id)
        for name, (dtype, is_vec) in CORE_FIELDS.items():
            arr = np.ascontiguousarray(getattr(self, name), dtype=dtype)
            want = (n, self.dim) if is_vec else (n,)
            if arr.shape != want:
                raise ValueError(f"field {name!r} has shape {arr.shape}, expected {want}")
            setattr(self, name, arr)
        for name, arr in self.extra.items():
            if len(arr) != n:
                raise ValueError(f"extra field {name!r} has length {len(arr)}, expected {n}")
        if n and self.next_id <= int(self.id.max()):
            self.next_id = int(self.id.max()) + 1
        if n > 1:
            # a sort, not np.unique: numpy 2's hashed unique took 2.4 s for 2.9 M ids, this 0.2 s
            ids = np.sort(self.id)
            if (ids[1:] == ids[:-1]).any():
                raise ValueError("particle ids are not unique")

    @property
    def n(self) -> int:
        return len(self.id)

    @classmethod
    def create(cls, x: np.ndarray, m: np.ndarray | float, *, v=None, rho=None, phase=0,
               kind: Kind | np.ndarray = Kind.FLUID, first_id: int = 0) -> "ParticleSet":
        """New particles at positions ``x`` (N, dim) with fresh ids from ``first_id``."""
        x = np.atleast_2d(np.asarray(x, dtype=np.float64))
        n, dim = x.shape
        full = lambda val, dt: np.broadcast_to(np.asarray(val, dtype=dt), (n,)).copy()
        ids = np.arange(first_id, first_id + n, dtype=np.int64)
        rho_arr = full(1.0 if rho is None else rho, np.float64)
        m_arr = full(m, np.float64)
        return cls(dim=dim, id=ids, x=x.copy(),
                   v=np.zeros_like(x) if v is None else np.asarray(v, dtype=np.float64).copy(),
                   rho=rho_arr, p=np.zeros(n), m=m_arr, vol=m_arr / rho_arr,
                   phase=full(phase, np.int8), kind=full(int(kind) if np.isscalar(kind) else kind, np.int8),
                   next_id=first_id + n)

    def fields(self) -> dict[str, np.ndarray]:
        """All per-particle arrays by name (core first, then extra)."""
        out = {name: getattr(self, name) for name in CORE_FIELDS}
        out.update(self.extra)
        return out

    def take(self, index: np.ndarray) -> "ParticleSet":
        """A new set holding the particles ``index`` (an index array or boolean mask),
        in that order; the id counter is kept so removed ids are never reused."""
        f = {k: a[index] for k, a in self.fields().items()}
        extra = {k: f.pop(k) for k in list(self.extra)}
        return ParticleSet(dim=self.dim, next_id=self.next_id, extra=extra, **f)

    def reorder(self, order: np.ndarray) -> None:
        """Permute (or, with a subset of indices or a mask, reduce) every array in place
        by ``order``: cell-ordered locality, deletion of outflow particles."""
        for name in CORE_FIELDS:
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))
        for name in self.extra:
            self.extra[name] = np.ascontiguousarray(self.extra[name][order])

    def append(self, other: "ParticleSet") -> np.ndarray:
        """Add ``other``'s particles with new ids from this set's counter; returns the ids."""
        if other.dim != self.dim:
            raise ValueError("cannot append particles of another dimension")
        new_ids = np.arange(self.next_id, self.next_id + other.n, dtype=np.int64)
        for name in CORE_FIELDS:
            src = new_ids if name == "id" else getattr(other, name)
            setattr(self, name, np.concatenate([getattr(self, name), src]))
        for name, arr in self.extra.items():
            add = other.extra.get(name)
            if add is None:
                add = np.zeros((other.n,) + arr.shape[1:], dtype=arr.dtype)
            self.extra[name] = np.concatenate([arr, add])
        self.next_id += other.n
        return new_ids

    def total_mass(self, kind: Kind = Kind.FLUID) -> float:
        return float(self.m[self.kind == kind].sum())

    def total_momentum(self, kind: Kind = Kind.FLUID) -> np.ndarray:
        sel = self.kind == kind
        return (self.m[sel, None] * self.v[sel]).sum(axis=0)


def match_by_id(ids0, ids1):
    """Indices (i0, i1) with ids0[i0] == ids1[i1], ordered by id (ids are unique for the
    life of a run, so the same particle in two sets of it)."""
    _, i0, i1 = np.intersect1d(ids0, ids1, assume_unique=True, return_indices=True)
    return i0, i1
