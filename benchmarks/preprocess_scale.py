"""Scale benchmark of the preprocessing (issue 5): paper geometry, lattice +
tagging + packing at several dx, extrapolated to the paper's dx = 33.33 um
(~68 M particles; budget 24 GiB, 30 min on 2 cores). Writes JSON.

    python benchmarks/preprocess_scale.py --dx 1e-4 5e-5 --pack-iter 20 --converge-dx 1e-4 --out bench.json

Each dx runs in its own process (peak RSS per run). Extrapolation from the finest
run: lattice time ~ N (particles, ~ dx^-3), lattice memory = base + slope x N
(slope between the two finest runs); packing: the time per iteration and of the
quality evaluations ~ N_support ~ wall area / dx^2, times the iterations of the run
at --converge-dx (taken to convergence), the set-up (wall distance of every particle,
EDT of the lattice box) ~ N; extra memory (support arrays, candidate faces) ~ dx^-2;
peak = lattice memory + packing extra.

The paper's dx itself fits this machine (2 cores, 24 GiB): `--dx 3.333e-5 --converge-dx
3.333e-5 --converge-iter 300` measures it directly (22 min 55 s, 20.35 GiB peak, with the
dithered members, the default: results/preprocess_paper_dx_20261225_refresh_dithered.json;
`--members distance` 153 iterations instead of 184, 19 min 49 s: ..._20261225_refresh.json).
Every run and the machine's speed that day are in docs/packing.md, "Scale".
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PAPER_DX = 33.33e-6


def paper_lattice(dx: float, work: Path, out: dict):
    """The paper geometry's fluid mesh, wall shell (triangles) and lattice at ``dx``, R = 3 dx,
    with each stage's time into ``out``."""
    from pipeline.geometry.cad import build_nozzle
    from pipeline.geometry.lattice import PhaseSpec, build_lattice
    from pipeline.geometry.offset import build_shell
    from pipeline.geometry.patches import read_patched_stl
    from pipeline.geometry.repair import repair
    from pipeline.geometry.schema import Nozzle
    t = time.perf_counter()
    build_nozzle(Nozzle(), work, mesh_size=1e-3, mesh_curvature=16)
    out["geometry_s"] = time.perf_counter() - t
    t = time.perf_counter()
    mesh, _ = repair(read_patched_stl(work / "fluid.stl"), dx=dx)
    out["repair_s"] = time.perf_counter() - t
    R = 3 * dx
    t = time.perf_counter()
    (sv, sf), _, _ = build_shell(mesh, R)
    out["offset_s"] = time.perf_counter() - t
    liq = read_patched_stl(work / "liquid.stl")
    t = time.perf_counter()
    res = build_lattice(mesh, sv[sf], dx, R, PhaseSpec(0, [(1, liq.triangles)], [13.2, 1233.0]))
    out["lattice_s"] = time.perf_counter() - t
    out["counts"] = res.counts
    out["volume_rel_error"] = res.volumes["fluid_lattice"] / res.volumes["fluid_mesh"] - 1
    out["rss_after_lattice_GiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    return mesh, sv[sf], res


def one(dx: float, pack_iter: int, work: Path, pull: float = 0.1, floor: float = 1.0, members: bool = True,
        kappa: float = 0.0) -> dict:
    from pipeline.geometry.packing import pack
    out = {"dx": dx, "pack_pull": pull, "pack_floor": floor, "pack_members": "dithered" if members else "distance",
           "pack_kappa": kappa}
    mesh, shell, res = paper_lattice(dx, work, out)
    R = 3 * dx
    if pack_iter > 0:
        t = time.perf_counter()
        _, rep = pack(res.particles, mesh, shell, dx=dx, h=dx, R=R, max_iter=pack_iter, pull=pull, floor=floor,
                      members=members, kappa=kappa)
        out["pack_s"] = time.perf_counter() - t
        out["pack_iterations"] = rep.iterations
        out["pack_n_moving"] = rep.n_moving
        out["pack_n_support"] = rep.n_support
        out["pack_s_per_iter"] = rep.times_s["iterations"] / rep.iterations
        out["pack_times_s"] = rep.times_s
        out["pack_converged"] = rep.converged
        out["pack_released_at"] = next((e["it"] for e in rep.residual_history if e["phase"] == "released"), None)
        out["rss_after_pack_GiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
        out["pack_extra_GiB"] = max(out["rss_after_pack_GiB"] - out["rss_after_lattice_GiB"], 0.0)
        out["pack_before"], out["pack_after"] = rep.before, rep.after
        out["pack_sides"] = rep.sides
        out["pack_n_thin_wall_layer"] = rep.n_thin_wall_layer
    out["peak_rss_GiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    return out


def extrapolate(runs: list[dict], iters_full: int) -> dict:
    """Paper-dx estimate from the finest run; memory from the slope between the two
    finest runs (RSS = base + per-particle x N), since at coarse dx the fixed
    ~0.4 GiB of interpreter, Numba and gmsh dominates and would be scaled by N."""
    runs = sorted(runs, key=lambda x: x["dx"])
    r = runs[0]
    s3 = (r["dx"] / PAPER_DX) ** 3
    s2 = (r["dx"] / PAPER_DX) ** 2
    n_full = r["counts"]["total"] * s3
    est = {"from_dx": r["dx"], "particles": n_full, "lattice_s": r["lattice_s"] * s3}
    if len(runs) > 1:
        q = runs[1]
        per = (r["rss_after_lattice_GiB"] - q["rss_after_lattice_GiB"]) / (r["counts"]["total"] - q["counts"]["total"])
        base = r["rss_after_lattice_GiB"] - per * r["counts"]["total"]
        est["memory_lattice_GiB"] = base + per * n_full
        est["lattice_bytes_per_particle"] = per * 2**30
    else:
        est["memory_lattice_GiB"] = r["rss_after_lattice_GiB"] * s3
    if "pack_s_per_iter" in r:
        est["pack_support"] = r["pack_n_support"] * s2
        # iterations and metrics ~ the support (wall area / dx^2); the set-up queries
        # every particle (wall distance) and the lattice box (EDT): ~ N, dx^-3
        t = r["pack_times_s"]
        est["pack_s"] = r["pack_s_per_iter"] * s2 * iters_full + t["metrics"] * s2 + t["setup"] * s3
        est["pack_iterations_assumed"] = iters_full
        est["memory_pack_extra_GiB"] = r["pack_extra_GiB"] * s2
        est["memory_peak_GiB"] = est["memory_lattice_GiB"] + est["memory_pack_extra_GiB"]
        est["total_s"] = est["lattice_s"] + est["pack_s"]
    return est


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dx", type=float, nargs="+", default=[2e-4, 1e-4])
    p.add_argument("--pack-iter", type=int, default=20)
    p.add_argument("--full-iter", type=int, default=300,
                   help="packing iterations assumed at the paper's dx (pack's default max_iter), "
                        "unless --converge-dx measures them")
    p.add_argument("--converge-dx", type=float, default=None,
                   help="run this dx to convergence (--converge-iter at most): its iteration count "
                        "is the one extrapolated")
    p.add_argument("--converge-iter", type=int, default=400)
    p.add_argument("--pull", type=float, default=0.1, help="the packing's pull (pack's ``pull``)")
    p.add_argument("--floor", type=float, default=1.0, help="the packing's floor (pack's ``floor``)")
    p.add_argument("--members", choices=("distance", "dithered"), default="dithered",
                   help="the packing's surface-layer members (pack's ``members``)")
    p.add_argument("--kappa", type=float, default=0.0, help="the packing's kernel-sum pressure (pack's ``kappa``)")
    p.add_argument("--out", default="preprocess_scale.json")
    p.add_argument("--one", type=float, default=None, help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.one is not None:
        with tempfile.TemporaryDirectory() as d:
            print(json.dumps(one(a.one, a.pack_iter, Path(d), a.pull, a.floor, a.members == "dithered", a.kappa),
                             default=float))
        return
    runs = []
    for dx in a.dx:
        iters = a.converge_iter if dx == a.converge_dx else a.pack_iter
        res = subprocess.run([sys.executable, __file__, "--one", str(dx), "--pack-iter", str(iters),
                              "--pull", str(a.pull), "--floor", str(a.floor), "--members", a.members, "--kappa", str(a.kappa)],
                             capture_output=True, text=True, check=True)
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
        print(f"dx {dx:g}: {runs[-1]['counts']['total']} particles, lattice {runs[-1]['lattice_s']:.1f} s, "
              f"pack {runs[-1].get('pack_s', 0):.1f} s, peak {runs[-1]['peak_rss_GiB']:.2f} GiB", flush=True)
    from solver.io import write_json_atomic
    full_size = abs(min(a.dx) / PAPER_DX - 1.0) < 0.01
    full_iter = a.full_iter
    conv = [r for r in runs if r["dx"] == a.converge_dx and r.get("pack_converged")]
    if conv:
        full_iter = conv[0]["pack_iterations"]
    write_json_atomic(a.out, {"runs": runs, "paper_dx": PAPER_DX,
                              "extrapolated_to_paper_dx": extrapolate(runs, full_iter),
                              "iterations_from": (f"converged run at dx = {a.converge_dx:g}" if conv
                                                  else "assumed (--full-iter)"),
                              "note": ("measured: the finest run is at the paper's dx" if full_size
                                       else "extrapolated, not measured: the full size was not run"),
                              "loadavg_end": Path("/proc/loadavg").read_text().split()[:3]})


if __name__ == "__main__":
    main()
