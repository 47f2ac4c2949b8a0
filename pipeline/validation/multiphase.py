"""Shared read-outs of the multiphase validation cases (per-phase sums over snapshots)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from solver.io import list_snapshots, read_snapshot

#: a fluid particle "paired" has another within this fraction of dx (on a lattice: 1)
PAIRING_DISTANCE = 0.5


def snapshots(rundir, fields=("v", "m", "rho", "p", "vol", "phase", "kind")):
    """(t, ParticleSet) of every snapshot, fluid particles only."""
    out = []
    for snap in list_snapshots(rundir):
        ps, at = read_snapshot(snap, fields=fields)
        out.append((float(at["time"]), ps))
    return out


def phase_sums(ps, iphase: int) -> tuple[float, float, int]:
    """Mass, volume (sum m / rho) and count of the fluid particles of one phase."""
    sel = (ps.phase == iphase) & (ps.kind == 0)
    return float(ps.m[sel].sum()), float(ps.vol[sel].sum()), int(sel.sum())


def scaled_tolerance(tol: float, res_ratio: float) -> float:
    """A tolerance set at a reference resolution, relaxed below it as a first-order
    scheme's error grows (x 1 / res_ratio for res_ratio < 1)."""
    return tol if res_ratio >= 1.0 else tol / res_ratio


def pairing(ps, scene) -> dict:
    """Fraction of each phase's fluid particles with another fluid particle closer than
    PAIRING_DISTANCE dx, and the smallest separation in dx: the signature of the pairing
    instability (Dehnen & Aly 2012), which a B-spline kernel at large h / dx can show in
    a light phase. Periodic axes are wrapped (all or none)."""
    fl = ps.kind == 0
    lo = np.asarray(scene.domain.lo[: scene.dim], float)
    x = ps.x[fl, : scene.dim] - lo
    box = None
    if all(scene.domain.periodic[: scene.dim]):
        box = np.asarray(scene.domain.hi[: scene.dim], float) - lo
        x = np.mod(x, box)
    d = cKDTree(x, boxsize=box).query(x, 2)[0][:, 1] / scene.dx
    close = d < PAIRING_DISTANCE
    ph = ps.phase[fl]
    return {"fraction_by_phase": {p.name: float(close[ph == k].mean()) if (ph == k).any() else 0.0
                                  for k, p in enumerate(scene.phases)},
            "min_separation_dx": float(d.min())}
