"""Scale benchmark of the post-processing (issue: CCL + tree on a 10-million-particle
snapshot pair < 60 s, FTLE on 10 million particles < 60 s, on 2 cores).

    python benchmarks/post_scale.py --n 10000000 --out benchmarks/post_scale.json

Synthetic data: a jittered 3D lattice of N liquid particles, cut into droplets by slabs
of 8 dx (3 dx gas gaps) along x, then a second snapshot where every slab is split in two
(ids kept), so the tree finds breakups. Timings exclude Numba compilation (warm-up on a
small set first). Memory: peak RSS reported (two snapshots' arrays held at once).
"""

from __future__ import annotations

import argparse
import json
import resource
import time

import numpy as np


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--n", type=int, default=10_000_000)
    p.add_argument("--out", default="benchmarks/post_scale.json")
    a = p.parse_args()
    import numba

    from pipeline.post.droplets import find_droplets
    from pipeline.post.ftle import ftle_from_positions
    from pipeline.post.tree import build_tree
    from solver.io import write_json_atomic
    from solver.particles import ParticleSet

    dx = 1.0
    side = int(round(a.n ** (1 / 3)))

    def make(nside, split):
        gg = np.arange(nside, dtype=np.float64)
        x = np.stack(np.meshgrid(gg, gg, gg, indexing="ij"), -1).reshape(-1, 3)
        rng = np.random.default_rng(0)
        x += rng.uniform(-0.1, 0.1, x.shape)
        k = np.floor(gg[np.clip(np.rint(x[:, 0]).astype(int), 0, nside - 1)])
        # slabs of 8 dx separated by 3 dx of gas; split: each slab cut into two of 4 dx
        x[:, 0] += 3.0 * (k // 4) if split else 3.0 * (k // 8)
        return ParticleSet.create(x, 1.0, rho=1.0, phase=1)

    # warm-up (compilation)
    w0, w1 = make(12, False), make(12, True)
    build_tree(iter([find_droplets(w0, dx, liquid_phase=1), find_droplets(w1, dx, liquid_phase=1)]))
    ftle_from_positions(w0.x, w1.x, 1.0, 1.5)

    res = dict(n_particles=side**3, threads=numba.get_num_threads())
    ps0 = make(side, False)
    t = time.perf_counter()
    d0 = find_droplets(ps0, dx, liquid_phase=1)
    res["ccl_s_snapshot0"] = time.perf_counter() - t
    ps1 = make(side, True)
    t = time.perf_counter()
    d1 = find_droplets(ps1, dx, liquid_phase=1)
    res["ccl_s_snapshot1"] = time.perf_counter() - t
    t = time.perf_counter()
    tr = build_tree(iter([d0, d1]))
    res["tree_s"] = time.perf_counter() - t
    res["ccl_plus_tree_s"] = res["ccl_s_snapshot0"] + res["ccl_s_snapshot1"] + res["tree_s"]
    res["n_droplets"] = [len(d0), len(d1)]
    res["n_breakups"] = sum(e["kind"] == "breakup" for e in tr.events)
    t = time.perf_counter()
    lam = ftle_from_positions(ps0.x, ps1.x, 1.0, 1.5 * dx)
    res["ftle_s"] = time.perf_counter() - t
    res["ftle_finite_fraction"] = float(np.isfinite(lam).mean())
    res["peak_rss_GiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    res["targets_s"] = {"ccl_plus_tree": 60, "ftle": 60}
    write_json_atomic(a.out, res)
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
