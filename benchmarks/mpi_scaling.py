"""MPI scaling of the solver (solver.parallel; docs/mpi.md): strong scaling 1 -> 2 ranks
on this machine, the time spent in halo exchange, and a weak/strong-scaling model for a
cluster built from the measured per-particle cost and halo volume, set against the
paper's run (Chaussonnet et al. 2020 sec. 5: 68 M particles on 2,000 cores, 440,000
steps, 391,000 CPU hours).

    python benchmarks/mpi_scaling.py [--nx 100] [--steps 150] [--repeats 2]

Writes benchmarks/results/mpi_scaling_<date>.json and .png. Not a test: timings depend
on the machine and its load (the load average is recorded with them). Each
configuration runs as `mpiexec -n RANKS python benchmarks/mpi_scaling.py --worker ...`
with NUMBA_NUM_THREADS fixed; configurations are interleaved over the repeats and the
median is reported. Times exclude JIT compilation (the first step is dropped).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: Cluster network assumed by the model (not measured here): InfiniBand HDR-class
#: point-to-point latency and per-link bandwidth; collectives cost LATENCY * log2(P).
LATENCY_S = 2e-6
BANDWIDTH_BPS = 10e9
#: least cost of a halo row relative to an owned row assumed by the model (binning,
#: sorting, packing, copies): the in-process measurement resolves only differences of
#: a few ms, and measured about 0 on this machine
HALO_ROW_FLOOR = 0.1
#: the paper's run (sec. 5 of the reference): particles, cores, steps, CPU hours
PAPER = {"particles": 68e6, "cores": 2000, "steps": 440_000, "cpu_hours": 391_000}


def scene_files(work: Path, nx: int) -> dict[str, Path]:
    """Taylor-Green (2D, continuity + delta + shifting) at nx^2 particles, and the 3D
    shear wave (summation density, 10 x 10 x 20 = 2,000 particles) for the 3D cost
    per particle."""
    tg = yaml.safe_load((ROOT / "config/validation/taylor-green.yaml").read_text())
    tg["dx"] = 1.0 / nx
    tg["time"] = {"t_end": 10.0, "output_interval": 10.0}
    tg["output"] = {"checkpoint_every": 10**9}
    sw = yaml.safe_load((ROOT / "config/validation/shear-wave.yaml").read_text())
    sw["dx"] = 1.0 / 20
    sw["time"] = {"t_end": 10.0, "output_interval": 10.0}
    sw["output"] = {"checkpoint_every": 10**9}
    out = {}
    for name, s in (("taylor-green-2d", tg), ("shear-wave-3d", sw)):
        out[name] = work / f"{name}.yaml"
        out[name].write_text(yaml.safe_dump(s))
    return out


def worker(scene: str, out: str, steps: int) -> None:
    """Run under mpiexec; rank 0 prints one JSON line of the run's statistics."""
    import dataclasses

    from pipeline.solve import solve
    from solver.parallel.comm import world
    st = solve(scene, out, progress=False, max_steps=steps)
    if world().rank == 0:
        print(json.dumps(dataclasses.asdict(st)))


def launch(scene: Path, ranks: int, threads: int, steps: int, work: Path) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), PYTHONPATH=str(ROOT))
    mpiexec = Path(sys.executable).parent / "mpiexec"
    out = work / f"run-{scene.stem}-{ranks}x{threads}"
    r = subprocess.run([str(mpiexec), "-n", str(ranks), sys.executable, __file__, "--worker", str(scene),
                        str(out), str(steps)], env=env, capture_output=True, text=True, check=True)
    st = json.loads(r.stdout.strip().splitlines()[-1])
    # the first step carries the JIT cache load, the closing checkpoint is written once a run
    loop = st["wall_s"] - st["first_step_s"] - st.get("final_io_s", 0.0)
    n_steps = st["n_steps"] - 1
    return {"ranks": ranks, "threads": threads, "n_particles": st["n_particles"], "steps": n_steps,
            "step_s": loop / n_steps, "halo_s_per_step": st["halo_s"] / st["n_steps"],
            "migrate_s_per_step": st["migrate_s"] / st["n_steps"], "ghosts_per_rank": st["ghosts_per_step"]}


def ghost_cost(scene: Path, ghost_fraction: float = 0.5, repeats: int = 15) -> dict:
    """Seconds per particle of an owned row and of a halo row in one evaluation (one
    thread, in this process): the same cell-sorted particles evaluated (a) with every
    row owned and (b) with the last ``ghost_fraction`` of the rows as halo rows, which
    get no neighbour list (solver.parallel.scheme); (c) the owned rows alone. Halo
    rows cost (b - c) / ghosts: binning, sorting and row loops with nothing to sum."""
    import time

    import numba
    import numpy as np

    from pipeline.scene import load_scene
    from pipeline.solve import prepare, solver_config
    from solver.neighbours import cell_order
    from solver.scheme import Scheme
    numba.set_num_threads(1)
    sc, ps, patches = prepare(load_scene(scene), scene)
    cfg = solver_config(sc, patches)
    ps.reorder(cell_order(ps.x, cfg.box, Scheme(cfg).radius))
    n_own = int(ps.n * (1 - ghost_fraction))

    class Halo(Scheme):
        def owned_rows(self, q):
            return n_own

    cases = {"all": (Scheme(cfg), ps.take(np.arange(ps.n))), "halo": (Halo(cfg), ps.take(np.arange(ps.n))),
             "own": (Scheme(cfg), ps.take(np.arange(n_own)))}
    best = {k: math.inf for k in cases}
    for r in range(repeats + 1):  # interleaved, fastest of each: the least disturbed by load
        for k, (scheme, q) in cases.items():
            t0 = time.perf_counter()
            scheme.evaluate(q, q.v.copy())
            if r:  # the first round compiles
                best[k] = min(best[k], time.perf_counter() - t0)
    t_all, t_halo, t_own = best["all"], best["halo"], best["own"]
    return {"owned_s": t_all / ps.n, "ghost_s": max(t_halo - t_own, 0.0) / (ps.n - n_own),
            "evaluation_s": {"all_owned": t_all, "with_halo_rows": t_halo, "owned_only": t_own}}


def bytes_per_ghost(dim: int, continuity: bool) -> tuple[int, int]:
    """Bytes a ghost carries in the first halo message (every field of the data layout
    plus the integrator's a, drho and v_eval) and in the refreshes of one evaluation
    (paper scheme: summation rho, vol; walls rho, p, vol, v_visc; markers v, p, rho;
    buffers v, p, rho, vol, v_eval; surface tension grad c)."""
    full = 8 + 3 * 8 * dim + 4 * 8 + 2 + 8 * dim + (8 if continuity else 0) + 8 * dim
    refresh = 8 * (2 + (3 + dim) + (2 + dim) + (3 + 2 * dim) + dim)
    return full, refresh


def model(c_p: float, c_g: float, n_per_rank: float, ranks: int, ghost_layers: float, dim: int = 3,
          decomposition: str = "cubes", cross_section: float | None = None) -> dict:
    """Time per step of one rank: owned rows at c_p, halo rows at c_g (measured by
    :func:`ghost_cost`), plus halo messages and collectives.

    cubes (recursive bisection, modelled only): a cube of s = n^(1/3) particles a side
    has (s + 2 L)^3 - s^3 ghosts from 26 neighbours (L = R / dx layers);
    slabs (implemented): 2 L C ghosts (C = particles in the cross-section) from 2
    neighbours while a slab is at least L thick."""
    full, refresh = bytes_per_ghost(dim, continuity=False)
    if decomposition == "cubes":
        s = n_per_rank ** (1.0 / dim)
        ghosts = (s + 2 * ghost_layers) ** dim - s**dim
        partners = 3**dim - 1
    else:
        thick = n_per_rank / cross_section
        partners = 2 * math.ceil(ghost_layers / thick)
        ghosts = 2 * ghost_layers * cross_section
    messages = partners * (18 + 15)  # fields of the first message + refreshed arrays
    comm = messages * LATENCY_S + ghosts * (full + refresh) / BANDWIDTH_BPS
    collectives = 8 * LATENCY_S * math.log2(max(ranks, 2))
    compute = n_per_rank * c_p + ghosts * c_g
    t = compute + comm + collectives
    return {"ranks": ranks, "n_per_rank": n_per_rank, "ghosts": ghosts, "compute_s": compute,
            "comm_s": comm + collectives, "step_s": t, "efficiency": n_per_rank * c_p / t}


def plot(res: dict, png: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    m = res["measured"]["taylor-green-2d"]
    labels = [f"{r['ranks']} rank x {r['threads']} thr" for r in m]
    comp = [r["step_s"] - r["halo_s_per_step"] for r in m]
    halo = [r["halo_s_per_step"] for r in m]
    a.bar(labels, comp, label="compute (incl. migration)")
    a.bar(labels, halo, bottom=comp, label="halo exchange (incl. waits)")
    a.set_ylabel("wall time per step [s]")
    a.set_title(f"strong scaling, Taylor-Green {m[0]['n_particles']} particles (this machine)", fontsize=9)
    a.legend(fontsize=8)
    for key, style, lab in (("weak_cubes", "o-", "weak, cubes, 34k/core"),
                            ("strong_cubes", "s--", "strong, 68 M, cubes"),
                            ("weak_slabs", "^-", "weak, slabs (implemented)")):
        rows = res["model"][key]
        b.semilogx([r["ranks"] for r in rows], [r["efficiency"] for r in rows], style, label=lab, ms=4)
    b.axvline(PAPER["cores"], color="grey", lw=0.8)
    b.text(PAPER["cores"], 0.05, " paper: 2,000 cores", fontsize=8, color="grey")
    b.set_ylim(0, 1.05)
    b.set_xlabel("cores (1 thread per rank)")
    b.set_ylabel("parallel efficiency (model)")
    b.set_title("cluster model from the measured 3D cost per particle", fontsize=9)
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--nx", type=int, default=100)
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--worker", nargs=3, metavar=("SCENE", "OUT", "STEPS"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args.worker[0], args.worker[1], int(args.worker[2]))
    configs = {"taylor-green-2d": [(1, 1), (2, 1), (1, 2)], "shear-wave-3d": [(1, 1)]}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        scenes = scene_files(work, args.nx)
        runs: dict = {(s, c): [] for s, cs in configs.items() for c in cs}
        for _ in range(args.repeats):  # interleaved, so load drifts hit every configuration
            for (s, (ranks, threads)) in runs:
                runs[(s, (ranks, threads))].append(launch(scenes[s], ranks, threads, args.steps, work))
    measured = {s: [] for s in configs}
    for (s, _), rr in runs.items():
        med = dict(rr[0])
        for k in ("step_s", "halo_s_per_step", "migrate_s_per_step"):
            med[k] = statistics.median(r[k] for r in rr)
        # other jobs share the machine: the fastest repeat is the least disturbed one
        med["step_s_min"] = min(r["step_s"] for r in rr)
        med["repeats"] = [r["step_s"] for r in rr]
        med["halo_fraction"] = med["halo_s_per_step"] / med["step_s"]
        measured[s].append(med)
    tg = measured["taylor-green-2d"]
    t1 = tg[0]["step_s"]
    speedup = {f"{r['ranks']}x{r['threads']}": t1 / r["step_s"] for r in tg}
    speedup_min = {f"{r['ranks']}x{r['threads']}": tg[0]["step_s_min"] / r["step_s_min"] for r in tg}
    c_p2 = tg[0]["step_s"] / tg[0]["n_particles"]
    two = next(r for r in tg if r["ranks"] == 2)
    # the model's compute term for the measured 2-rank run: (owned + ghosts) x c_p
    check = {"predicted_compute_s": two["n_particles"] / 2 * c_p2,  # + ghosts x c_g (small)
             "measured_compute_s": two["step_s"] - two["halo_s_per_step"]}
    c_p3 = measured["shear-wave-3d"][0]["step_s"] / measured["shear-wave-3d"][0]["n_particles"]
    with tempfile.TemporaryDirectory() as tmp:
        gc = ghost_cost(scene_files(Path(tmp), args.nx)["taylor-green-2d"])
    # the 2D ratio halo row / owned row is an upper bound for 3D (a 3D owned row sums
    # ~4x the neighbours, a halo row costs about the same); the 3D split alone is
    # within the noise of this shared machine
    c_g3 = c_p3 * max(gc["ghost_s"] / gc["owned_s"], HALO_ROW_FLOOR)
    layers = 3.0  # R = 3h, h = dx (paper sec. 2)
    paper_per_rank = PAPER["particles"] / PAPER["cores"]
    cores = [2**k for k in range(1, 15)]
    res = {
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": {"cores": os.cpu_count(), "load_average": os.getloadavg()},
        "measured": measured,
        "speedup_vs_1x1": speedup,
        "speedup_vs_1x1_fastest_repeats": speedup_min,
        "cost_per_particle_step_s": {"2d_taylor_green": c_p2, "3d_shear_wave": c_p3,
                                     "3d_halo_row": c_g3},
        "halo_row_cost_3d": gc,
        "model_check_2_ranks": check,
        "paper": {**PAPER, "core_s_per_particle_step": PAPER["cpu_hours"] * 3600 / (PAPER["particles"] * PAPER["steps"]),
                  "particles_per_core": paper_per_rank},
        "model_assumptions": {"latency_s": LATENCY_S, "bandwidth_Bps": BANDWIDTH_BPS, "ghost_layers": layers,
                              "bytes_per_ghost_full_refresh": bytes_per_ghost(3, False),
                              "note": "halo rows have no neighbour lists: they cost c_g (binning, "
                                      "row loops); c_g / c_p measured in-process on the 2D case "
                                      "(an upper bound for 3D), at least HALO_ROW_FLOOR",
                              "halo_row_floor": HALO_ROW_FLOOR},
        "model": {
            "weak_cubes": [model(c_p3, c_g3, paper_per_rank, p, layers) for p in cores],
            "strong_cubes": [model(c_p3, c_g3, PAPER["particles"] / p, p, layers) for p in cores
                             if PAPER["particles"] / p > 2000],
            # slabs 10 R thick through a 400 x 400 cross-section (a 13 mm nozzle box at dx = 33 um)
            "weak_slabs": [model(c_p3, c_g3, 400 * 400 * 30, p, layers, decomposition="slabs",
                                 cross_section=400 * 400)
                           for p in cores],
        },
    }
    at_paper = model(c_p3, c_g3, paper_per_rank, PAPER["cores"], layers)
    res["model_at_paper_point"] = at_paper
    stamp = dt.date.today().strftime("%Y%m%d")
    out = HERE / "results" / f"mpi_scaling_{stamp}"
    from solver.io import write_json_atomic  # noqa: E402 (the project is importable from ROOT)
    write_json_atomic(out.with_suffix(".json"), res)
    plot(res, out.with_suffix(".png"))
    print(json.dumps({"speedup": speedup, "speedup_fastest": speedup_min, "model_check": check,
                      "halo_fraction": {f"{r['ranks']}x{r['threads']}": r["halo_fraction"] for r in tg},
                      "ghosts_2_ranks": tg[1]["ghosts_per_rank"], "c_p3": c_p3, "c_g3": c_g3,
                      "paper_core_s_per_particle_step": res["paper"]["core_s_per_particle_step"],
                      "model_at_paper": at_paper}, indent=1))


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
