"""Quiescent restart of a packed start against its lattice (validation-data.md 3.5,
last target: the spurious velocity after 100 steps of a quiescent WCSPH run should
stay below 1e-3 c). Writes JSON.

    python benchmarks/packing_quiescent.py config/tiny_nozzle.yaml \
        --lattice results/tiny_nozzle/lattice/particles.h5 \
        --packed results/tiny_nozzle/pack/packed.h5 \
        [--settled results/tiny_nozzle/settle/settled.h5] --steps 100 --out quiescent.json

The scene is run as it is, except that every inlet's velocity is ~0 and surface
tension is off (the liquid sheet's initial shape is not a capillary equilibrium;
pipeline.geometry.settling.quiescent_overrides), so any motion comes from the start's
density (kernel-sum) noise and the wall aliasing. ``--settled`` adds the start of
`airblast settle` (the packed start after a damped run of the solver).
Reported per phase: max and RMS |u| of the fluid after ``steps`` steps, over that
phase's speed of sound. ``--p-back P`` runs it at another background pressure (every
phase's, and the outlets' pressure): the background pressure turns the packing's
zero-order residual h |sum_j V_j grad W_ij| into a force, so this separates that part of
the spurious velocity from the part of the kernel-sum noise (docs/packing.md).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np


def one(scene_path: Path, particles: Path, steps: int, p_back: float | None = None) -> dict:
    from pipeline.geometry.settling import quiescent_overrides
    from pipeline.scene import load_scene
    from pipeline.solve import solve
    from solver.io import read_snapshot
    from solver.particles import Kind
    over = quiescent_overrides(scene_path, particles, p_back)
    scene = load_scene(scene_path, over)
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        stats = solve(scene_path, Path(d) / "run", overrides=over, progress=False, max_steps=steps)
        wall = time.perf_counter() - t
        last = sorted((Path(d) / "run" / "checkpoints").glob("*.h5"))[-1]
        ps, attrs = read_snapshot(last)
    out = {"particles": str(particles), "steps": int(stats.n_steps), "t": float(attrs.get("time", np.nan)),
           "wall_s": wall, "phases": {}}
    fluid = ps.kind == Kind.FLUID
    for k, ph in enumerate(scene.phases):
        sel = fluid & (ps.phase == k)
        if not sel.any():
            continue
        u = np.linalg.norm(ps.v[sel], axis=1)
        c = ph.c
        out["phases"][ph.name] = {"n": int(sel.sum()), "c": c, "u_max": float(u.max()),
                                  "u_rms": float(np.sqrt((u**2).mean())),
                                  "u_max_over_c": float(u.max() / c) if c else None,
                                  "u_rms_over_c": float(np.sqrt((u**2).mean()) / c) if c else None}
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("scene")
    p.add_argument("--lattice", required=True)
    p.add_argument("--packed", required=True)
    p.add_argument("--settled", default=None, help="the packed start after `airblast settle`")
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--p-back", type=float, default=None,
                   help="background pressure of every phase and the outlets' pressure [Pa] (default: the scene's)")
    p.add_argument("--out", default="packing_quiescent.json")
    a = p.parse_args()
    res = {"scene": a.scene, "target": "u_max < 1e-3 c after 100 steps (validation-data.md 3.5)",
           "p_back": a.p_back,
           "lattice": one(Path(a.scene), Path(a.lattice), a.steps, a.p_back),
           "packed": one(Path(a.scene), Path(a.packed), a.steps, a.p_back)}
    if a.settled:
        res["settled"] = one(Path(a.scene), Path(a.settled), a.steps, a.p_back)
    from solver.io import write_json_atomic
    write_json_atomic(a.out, res)
    for k in [k for k in ("lattice", "packed", "settled") if k in res]:
        print(k, {n: (round(v["u_max_over_c"], 6), round(v["u_rms_over_c"], 6)) for n, v in res[k]["phases"].items()})


if __name__ == "__main__":
    main()
