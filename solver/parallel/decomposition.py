"""Slabs along one axis, balanced by particle count (paper section 3: the domain is
split among ranks; here slabs along the longest axis of the box, the nozzle axis of
an airblast scene).

Rank r owns the particles with ``cuts[r-1] <= x[axis] < cuts[r]`` (cuts[-1] = -inf,
cuts[size-1] = +inf), so particles that leave the box along a free axis stay owned.
Cuts are placed at the count quantiles of a histogram of the axis coordinate; with
the histogram summed over ranks (one Allreduce of ``BINS_PER_RANK * size`` integers)
the same function rebalances a running simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..neighbours import Box

#: histogram resolution of the balancing: the slab counts are balanced to within the
#: particles of one bin, 1 / (BINS_PER_RANK * size) of the domain length
BINS_PER_RANK = 256
#: rebalance when the largest slab holds this much more than the mean
IMBALANCE = 1.05


def decomposition_axis(box: Box) -> int:
    """The longest axis of the box (the first of equal ones): the fewest halo
    particles per slab for a given slab count."""
    return int(np.argmax(box.length))


def histogram(coord: np.ndarray, nbins: int, lo: float, hi: float) -> np.ndarray:
    """Counts of ``coord`` in ``nbins`` equal bins of [lo, hi] (ends clipped in)."""
    idx = np.floor((coord - lo) / (hi - lo) * nbins).astype(np.int64)
    return np.bincount(np.clip(idx, 0, nbins - 1), minlength=nbins)


def balanced_cuts(counts: np.ndarray, lo: float, hi: float, size: int) -> np.ndarray:
    """Interior cut positions (size - 1,) at the bin edges nearest to the count
    quantiles k N / size of the histogram ``counts`` over [lo, hi]."""
    edges = np.linspace(lo, hi, len(counts) + 1)
    cum = np.concatenate([[0], np.cumsum(counts)])
    target = cum[-1] * np.arange(1, size) / size
    k = np.searchsorted(cum, target)
    # of the two edges around each quantile, the closer in count
    below = np.clip(k - 1, 0, len(cum) - 1)
    k = np.where(np.abs(cum[below] - target) <= np.abs(cum[np.clip(k, 0, len(cum) - 1)] - target), below, k)
    return edges[np.clip(k, 0, len(edges) - 1)]


@dataclass
class Slabs:
    box: Box
    axis: int
    cuts: np.ndarray  # (size - 1,) ascending

    @property
    def size(self) -> int:
        return len(self.cuts) + 1

    def owner(self, x: np.ndarray) -> np.ndarray:
        """Rank owning each position (N, dim)."""
        return np.searchsorted(self.cuts, x[:, self.axis], side="right").astype(np.int64)

    def bounds(self, rank: int) -> tuple[float, float]:
        """The slab of ``rank`` along the axis (the outer ones end at the box)."""
        a = self.cuts[rank - 1] if rank > 0 else self.box.lo[self.axis]
        b = self.cuts[rank] if rank < self.size - 1 else self.box.hi[self.axis]
        return float(a), float(b)

    def extent(self, rank: int, coord: np.ndarray) -> tuple[float, float] | None:
        """[min, max] of a rank's particle coordinates along the axis, taken on a
        periodic axis as the images nearest to its slab (a particle that drifted
        across the periodic end stays next to its slab); None without particles."""
        if coord.size == 0:
            return None
        if self.box.periodic[self.axis]:
            a, b = self.bounds(rank)
            c, L = 0.5 * (a + b), float(self.box.length[self.axis])
            coord = c + (coord - c) - L * np.floor((coord - c) / L + 0.5)
        return float(coord.min()), float(coord.max())

    def distance(self, coord: np.ndarray, interval: tuple[float, float]) -> np.ndarray:
        """Distance along the axis from each coordinate to [a, b], periodic images
        included on a periodic axis."""
        a, b = interval
        if not self.box.periodic[self.axis]:
            return np.maximum(np.maximum(a - coord, coord - b), 0.0)
        L = float(self.box.length[self.axis])
        if b - a >= L:
            return np.zeros_like(coord)
        u = np.mod(coord - a, L)
        return np.where(u <= b - a, 0.0, np.minimum(u - (b - a), L - u))
