"""Migration: particles whose position left their rank's slab move to the owner
(all fields, ids unchanged). Run at the start of a step, so during the step a rank
holds only what it owned at its start; the halo (:mod:`.halo`) is built from the
ranks' actual extents, so a particle that drifted out during the step is still
surrounded by its neighbours."""

from __future__ import annotations

import numpy as np

from ..particles import ParticleSet
from .decomposition import Slabs
from .exchange import exchange_rows, resize_rows


def migrate(comm, ps: ParticleSet, slabs: Slabs) -> int:
    """Send every particle to the owner of its position; returns how many left."""
    owner = slabs.owner(ps.x)
    leave = owner != comm.rank
    send = {q: np.nonzero(owner == q)[0] for q in np.unique(owner[leave]).tolist()}
    got = exchange_rows(comm, ps, send)
    resize_rows(ps, ~leave, list(got.values()))
    return int(leave.sum())
