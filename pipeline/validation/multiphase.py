"""Shared read-outs of the multiphase validation cases (per-phase sums over snapshots)."""

from __future__ import annotations


from solver.io import list_snapshots, read_snapshot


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
