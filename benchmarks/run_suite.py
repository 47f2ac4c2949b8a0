"""The performance suite: one command, a JSON of results and PNG plots, and a regression
check against the previous suite result.

    python benchmarks/run_suite.py                  # default: a few minutes on 2 cores
    python benchmarks/run_suite.py --full           # more steps and repeats, larger cases
    python benchmarks/run_suite.py --fail-on-regression   # exit 1 if a case got > 10 % slower
    python benchmarks/run_suite.py --baseline OLD.json    # compare against that file
    python benchmarks/run_suite.py --replot benchmarks/results/suite_<stamp>.json

What it runs:
- each case (2D Taylor-Green, 3D periodic shear wave, 2D dam break; with --full also a
  2D Taylor-Green of 160,000 particles and the 3D tiny nozzle, when
  `results/tiny_nozzle/lattice/particles.h5` exists) as a whole solver process
  (`pipeline.solve.solve`, the code path of `airblast solve`, with `--max-steps`) on
  1 and 2 threads, interleaved over the repeats, each going on (`--restart`) from a
  copy of one untimed warm-up run of the case's `warmup` steps (benchmarks/cases.py), so
  the timing sees particles as a run has them, not the initial lattice; time per step
  excludes the first step (JIT cache load) and the closing checkpoint (RunStats.final_io_s;
  written once a run, it was 20 % of the 6 timed shear-wave steps); particle-steps/s and
  pair evaluations/s as RunStats counts them;
  peak resident memory of the process;
- memory per particle: the growth of peak RSS between two sizes of the same case
  (interpreter, Numba and JIT code cancel), against `airblast estimate`'s model;
- `benchmarks/roofline.py` (as a command) for the machine's peak and the per-stage
  time of each case (neighbour search, density, walls, forces, integration, I/O, ...)
  and the fraction of peak of each pass.

Writes benchmarks/results/suite_<date>_<commit>.json, suite_<date>_<commit>_{throughput,
stages,memory}.png, and suite_<date>_<commit>_roofline.{json,png}.

Regression check: the most recent earlier suite_*.json of the same mode (default or
--full; by its "created" time) is the baseline. A case (case, threads) whose median
time per step exceeds the baseline's by more than --threshold (10 %) is flagged: the
flag is printed and stored under "regressions" with both runs' load averages, since a
flag on a loaded machine (load above the 2 cores) may be the load, not the code; with
--fail-on-regression the exit code is 1. Cases whose particle count, step count or warm-up
differ from the baseline's are not compared.

Not a test: timings depend on the machine and its load (the load average is stored
with every run).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from cases import CASES as BENCH  # noqa: E402  (benchmarks/ is not a package)
from roofline import cpu_arch  # noqa: E402

#: case -> the shared case (benchmarks/cases.py: scene, overrides, warm-up) and the timed
#: steps (default, --full); the roofline.py case of its stages has the same name
CASES = {name: {**BENCH[name], "steps": steps} for name, steps in (
    ("taylor-green-2d", (30, 100)), ("shear-wave-3d", (6, 20)), ("dam-break-2d", (30, 100)),
    # the tiny nozzle (steps None) runs only with --full: its process takes ~30 s here
    ("tiny-nozzle-3d", (None, 6)))}
#: --full adds a larger Taylor-Green (beyond the L3 cache)
FULL_CASES = {"taylor-green-2d-large": {**BENCH["taylor-green-2d-large"], "steps": (None, 10)}}
#: memory per particle: a suite case and a second size of it (both 1 thread, 3 steps from
#: the lattice): the growth of peak RSS over the growth of N
MEMORY_PAIRS = {
    "2D (taylor-green)": ("taylor-green-2d", "config/validation/taylor-green.yaml", 1 / 200),
    "3D (shear-wave)": ("shear-wave-3d", "config/validation/shear-wave.yaml", 1 / 20),
}
STAGE_GROUPS = [  # (label, roofline.py timers summed)
    ("neighbour search", ["neighbours"]),
    ("density", ["density_pass", "density_gradient"]),
    ("walls", ["wall_state"]),
    ("surface tension", ["colour_gradient", "curvature"]),
    ("permeable boundaries", ["boundaries"]),
    ("EOS + dt", ["apply_eos", "dt_limits"]),
    ("forces", ["force_pass"]),
    ("integration", ["integration"]),
    ("sort", ["sort"]),
    ("I/O", ["io"]),
]


def loadavg() -> list[float]:
    try:
        return [float(x) for x in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        return []


def commit() -> tuple[str, bool]:
    def g(*a):
        try:
            return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return ""
    return g("rev-parse", "--short", "HEAD") or "nogit", bool(g("status", "--porcelain", "--untracked-files=no"))


# ------------------------------------------------------------------------------ runs
def worker(scene: str, over: str, out: str, steps: int, restart: bool) -> None:
    """One solver process (`--worker`): prints RunStats and the peak RSS as one JSON line.
    ``restart``: go on from the checkpoint in ``out`` (a copied warm-up run)."""
    import dataclasses
    import resource

    sys.path.insert(0, str(ROOT))
    from pipeline.solve import solve
    rss_import = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    st = solve(ROOT / scene, out, overrides=json.loads(over), progress=False, max_steps=steps,
               restart=restart)
    rec = dataclasses.asdict(st)
    rec["maxrss_bytes"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    rec["maxrss_after_import_bytes"] = rss_import * 1024
    print(json.dumps(rec))


def launch(scene: str, over: dict, steps: int, threads: int, work: Path, tag: str, timeout: float,
           warm: Path | None = None) -> dict:
    """A solver process of ``steps`` steps; from a copy of the warm-up run ``warm`` if given."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads))
    out = work / tag
    if warm is not None:
        shutil.rmtree(out, ignore_errors=True)
        shutil.copytree(warm, out)
    load = loadavg()
    t0 = time.perf_counter()
    try:
        r = subprocess.run([sys.executable, __file__, "--worker", scene, json.dumps(over), str(out), str(steps),
                            str(int(warm is not None))],
                           env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout} s", "loadavg_before": load}
    cmd_s = time.perf_counter() - t0
    if r.returncode != 0:
        return {"error": (r.stderr.strip().splitlines() or ["?"])[-1], "loadavg_before": load}
    st = json.loads(r.stdout.strip().splitlines()[-1])
    n = st["n_steps"]
    # the first step carries the JIT cache load, the closing checkpoint is written once a run
    loop = st["wall_s"] - st["first_step_s"] - st.get("final_io_s", 0.0)
    step_s = loop / max(n - 1, 1)
    return {"n_particles": st["n_particles"], "n_steps": n, "step_s": step_s,
            "particle_steps_per_s": st["n_particles"] / step_s,
            "pairs_per_s": st["pair_evaluations"] / n / step_s,
            "first_step_s": st["first_step_s"], "command_s": cmd_s, "maxrss_bytes": st["maxrss_bytes"],
            "loadavg_before": load, "loadavg_after": loadavg()}


def warm_up(name: str, c: dict, work: Path, timeout: float) -> Path | None:
    """The case's ``warmup`` steps, untimed, on all cores: a run directory whose checkpoint
    the timed runs go on from (benchmarks/cases.py)."""
    if not c.get("warmup"):
        return None
    r = launch(c["scene"], c["over"], c["warmup"], os.cpu_count() or 1, work, f"{name}_warmup", timeout)
    if "error" in r:
        raise RuntimeError(f"{name}: warm-up failed: {r['error']}")
    print(f"  {name}: {c['warmup']} warm-up steps ({r['command_s']:.0f} s)", flush=True)
    return work / f"{name}_warmup"


def run_cases(cases: dict, threads: list[int], repeats: int, full: bool, work: Path, timeout: float) -> list[dict]:
    runs: dict[tuple[str, int], list[dict]] = {}
    warm = {name: warm_up(name, c, work, timeout) for name, c in cases.items()}
    for rep in range(repeats):  # interleaved: case by case, thread count by thread count, per repeat
        for name, c in cases.items():
            steps = c["steps"][1 if full else 0]
            for thr in threads:
                r = launch(c["scene"], c["over"], steps, thr, work, f"{name}_t{thr}_r{rep}", timeout, warm[name])
                runs.setdefault((name, thr), []).append(r)
                msg = r.get("error") or (f"{1e3 * r['step_s']:.1f} ms/step, "
                                         f"{r['particle_steps_per_s']:.3g} particle-steps/s")
                print(f"  [{rep + 1}/{repeats}] {name} {thr} thr: {msg} (load {r['loadavg_before'][:1]})", flush=True)
    rows = []
    for (name, thr), rr in runs.items():
        ok = [r for r in rr if "error" not in r]
        row = {"case": name, "threads": thr, "about": cases[name]["about"], "repeats": len(rr), "runs": rr,
               "warmup_steps": cases[name].get("warmup", 0)}
        if ok:
            med = lambda k: statistics.median(r[k] for r in ok)  # noqa: E731
            row.update({"n_particles": ok[0]["n_particles"], "n_steps": ok[0]["n_steps"],
                        "step_s": med("step_s"), "step_s_min": min(r["step_s"] for r in ok),
                        "particle_steps_per_s": med("particle_steps_per_s"), "pairs_per_s": med("pairs_per_s"),
                        "maxrss_bytes": max(r["maxrss_bytes"] for r in ok),
                        "loadavg_1min": [r["loadavg_before"][0] for r in ok if r["loadavg_before"]]})
        else:
            row["error"] = rr[0].get("error")
        rows.append(row)
    return rows


def memory_per_particle(rows: list[dict], work: Path, timeout: float) -> list[dict]:
    """Both sizes of each pair as fresh 3-step runs from the lattice on 1 thread: the timed
    runs go on from a warm-up checkpoint, whose reading changes the peak RSS."""
    from pipeline.estimate import FIELD_BYTES  # the estimate's model, for comparison
    out = []
    for label, (case, scene, dx) in MEMORY_PAIRS.items():
        if not any(r["case"] == case for r in rows):
            continue
        c = {**CASES, **FULL_CASES}[case]
        ref = launch(c["scene"], c["over"], 3, 1, work, f"mem_{case}_ref", timeout)
        r = launch(scene, {"dx": dx}, 3, 1, work, f"mem_{case}", timeout)
        if "error" in r or "error" in ref:
            out.append({"label": label, "error": r.get("error") or ref.get("error")})
            continue
        pts = sorted([(ref["n_particles"], ref["maxrss_bytes"]), (r["n_particles"], r["maxrss_bytes"])])
        per = (pts[1][1] - pts[0][1]) / (pts[1][0] - pts[0][0])
        dim = 3 if "3D" in label else 2
        neigh = (4 / 3 * math.pi * 27 if dim == 3 else math.pi * 9)  # (R / dx)^d volume, h = dx
        out.append({"label": label, "n_particles": [n for n, _ in pts], "maxrss_bytes": [m for _, m in pts],
                    "bytes_per_particle": per, "estimate_model_bytes_per_particle": FIELD_BYTES + 1.3 * neigh * 4})
        print(f"  memory {label}: {per:.0f} B/particle (estimate model {out[-1]['estimate_model_bytes_per_particle']:.0f})",
              flush=True)
    return out


def run_roofline(cases: list[str], threads: list[int], full: bool, json_out: Path, timeout: float,
                 peak_from: list[str] | None = None) -> dict | None:
    cmd = [sys.executable, str(HERE / "roofline.py"), "--cases", *cases, "--threads", *map(str, threads),
           "--steps", "6" if full else "3", "--repeats", "3" if full else "2", "--out", str(json_out)]
    if peak_from:
        cmd += ["--peak-from", *map(str, peak_from)]
    print("  $ " + " ".join(cmd[1:]), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0 or not json_out.exists():
        print("  roofline.py failed: " + (r.stderr.strip().splitlines() or ["?"])[-1], flush=True)
        return None
    return json.loads(json_out.read_text())


def stage_table(rf: dict | None) -> list[dict]:
    rows = []
    for c in (rf or {}).get("cases", []):
        for thr, tr in c.get("threads", {}).items():
            s = tr["stage_s"]
            g = {lab: sum(s.get(k, 0.0) for k in keys) for lab, keys in STAGE_GROUPS}
            g["other evaluation"] = max(s.get("evaluate", 0.0) - sum(
                s.get(k, 0.0) for lab, keys in STAGE_GROUPS for k in keys
                if k not in ("integration", "sort", "io")), 0.0)
            rows.append({"case": c["case"], "threads": int(thr), "step_s": tr["step_s"] + s.get("sort", 0) + s.get("io", 0),
                         "stages_s": g, "neighbour_fill_list_s": s.get("fill_list", 0.0)})
    return rows


# ------------------------------------------------------------------------ regression
def find_baseline(results: Path, mode: str, exclude: Path) -> Path | None:
    best, best_t = None, ""
    for f in results.glob("suite_*.json"):
        if f.name.endswith("_roofline.json") or f.resolve() == exclude.resolve():
            continue
        try:
            d = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        if d.get("mode") == mode and d.get("created", "") > best_t:
            best, best_t = f, d["created"]
    return best


def compare(new: dict, old: dict, threshold: float) -> tuple[list[dict], list[dict]]:
    """(all comparisons, the flagged ones): median time per step of each (case, threads)."""
    old_rows = {(r["case"], r["threads"]): r for r in old.get("cases", []) if "step_s" in r}
    # another CPU (or one not recorded, before cpu_arch was stored) times differently
    other_cpu = old.get("cpu_arch") != new.get("cpu_arch")
    out = []
    for r in new["cases"]:
        o = old_rows.get((r["case"], r["threads"]))
        if o is None or "step_s" not in r:
            continue
        rec = {"case": r["case"], "threads": r["threads"], "old_step_s": o["step_s"], "new_step_s": r["step_s"],
               "old_loadavg_1min": o.get("loadavg_1min"), "new_loadavg_1min": r.get("loadavg_1min")}
        key = ("n_particles", "n_steps", "warmup_steps")
        if other_cpu:
            rec["comparable"] = False
            rec["why"] = f"other CPU ({old.get('cpu_arch', 'not recorded')} -> {new.get('cpu_arch')})"
        elif tuple(o.get(k, 0) for k in key) != tuple(r.get(k, 0) for k in key):
            rec["comparable"] = False
            rec["why"] = "particles, steps or warm-up differ"
        else:
            rec["comparable"] = True
            rec["change"] = r["step_s"] / o["step_s"] - 1.0
            rec["flag"] = rec["change"] > threshold
        out.append(rec)
    return out, [c for c in out if c.get("flag")]


# ---------------------------------------------------------------------------- plots
def plot(res: dict, stem: Path) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    pngs = []
    rows = [r for r in res["cases"] if "step_s" in r]
    names = list(dict.fromkeys(r["case"] for r in rows))
    thr = sorted({r["threads"] for r in rows})
    base = {(c["case"], c["threads"]): c for c in res.get("comparison", [])}
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, lab in ((axs[0], "particle_steps_per_s", "particle-steps / s"),
                         (axs[1], "pairs_per_s", "pair evaluations / s")):
        w = 0.8 / max(len(thr), 1)
        for k, t in enumerate(thr):
            xs, ys = [], []
            for i, n in enumerate(names):
                r = next((r for r in rows if r["case"] == n and r["threads"] == t), None)
                if r:
                    xs.append(i + (k - (len(thr) - 1) / 2) * w)
                    ys.append(r[key])
                    b = base.get((n, t))
                    if b and b.get("comparable") and key == "particle_steps_per_s":
                        old = r["n_particles"] / b["old_step_s"]
                        ax.plot(xs[-1], old, "_", color="k", ms=14, mew=2)
            ax.bar(xs, ys, w, label=f"{t} thread{'s' if t > 1 else ''}")
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=15, fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3, axis="y", which="both")
    axs[0].legend(fontsize=8, title="black bar: baseline run", title_fontsize=7)
    fig.suptitle(f"airblast suite {res['commit']} ({res['date']}), load {res['loadavg_before'][:1]}", fontsize=10)
    p = f"{stem}_throughput.png"
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    pngs.append(p)

    st = res.get("stages", [])
    if st:
        labels = [g for g, _ in STAGE_GROUPS] + ["other evaluation"]
        fig, ax = plt.subplots(figsize=(9, 0.45 * len(st) + 1.8))
        ylab = [f"{s['case']} {s['threads']}t ({1e3 * s['step_s']:.1f} ms)" for s in st]
        left = np.zeros(len(st))
        for k, lab in enumerate(labels):
            frac = np.array([s["stages_s"].get(lab, 0.0) / sum(s["stages_s"].values()) for s in st])
            if frac.max() <= 0:
                continue
            ax.barh(range(len(st)), 100 * frac, left=100 * left, label=lab, color=f"C{k % 10}",
                    hatch="//" if k >= 10 else None)
            left += frac
        ax.set_yticks(range(len(st)))
        ax.set_yticklabels(ylab, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("% of the sum of the stages' medians (median ms per step in brackets)")
        ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.18))
        ax.set_title("time per solver stage (benchmarks/roofline.py, in-process timers)", fontsize=10)
        p = f"{stem}_stages.png"
        fig.savefig(p, dpi=110, bbox_inches="tight")
        plt.close(fig)
        pngs.append(p)

    mem = [m for m in res.get("memory", []) if "bytes_per_particle" in m]
    rss = [r for r in rows if r["threads"] == 1]
    if mem or rss:
        fig, ax = plt.subplots(figsize=(7, 3.8))
        labs, meas, model = [], [], []
        for m in mem:
            labs.append(f"{m['label']}\nmarginal")
            meas.append(m["bytes_per_particle"])
            model.append(m["estimate_model_bytes_per_particle"])
        for r in rss:
            labs.append(f"{r['case']}\nRSS / N")
            meas.append(r["maxrss_bytes"] / r["n_particles"])
            model.append(float("nan"))
        x = np.arange(len(labs))
        ax.bar(x - 0.2, meas, 0.4, label="measured (peak RSS)")
        ax.bar(x + 0.2, model, 0.4, label="`airblast estimate` model")
        ax.set_xticks(x)
        ax.set_xticklabels(labs, fontsize=7)
        ax.set_yscale("log")
        ax.set_ylabel("bytes per particle")
        ax.grid(alpha=0.3, axis="y", which="both")
        ax.legend(fontsize=8)
        ax.set_title("memory per particle (marginal: growth of peak RSS between two sizes)", fontsize=9)
        p = f"{stem}_memory.png"
        fig.savefig(p, dpi=110, bbox_inches="tight")
        plt.close(fig)
        pngs.append(p)
    return pngs


def report(res: dict) -> str:
    L = [f"suite {res['stamp']} ({res['mode']}), load before {res['loadavg_before']}, after {res.get('loadavg_after')}"]
    for r in res["cases"]:
        if "step_s" in r:
            L.append(f"  {r['case']:22s} {r['threads']} thr  N {r['n_particles']:7d}  {1e3 * r['step_s']:8.2f} ms/step  "
                     f"{r['particle_steps_per_s']:.3g} particle-steps/s  {r['pairs_per_s']:.3g} pairs/s  "
                     f"RSS {r['maxrss_bytes'] / 2**20:.0f} MiB  load {r.get('loadavg_1min')}")
        else:
            L.append(f"  {r['case']:22s} {r['threads']} thr  ERROR {r.get('error')}")
    for m in res.get("memory", []):
        if "bytes_per_particle" in m:
            L.append(f"  memory {m['label']}: {m['bytes_per_particle']:.0f} B/particle "
                     f"(estimate model {m['estimate_model_bytes_per_particle']:.0f})")
    if res.get("baseline"):
        L.append(f"  baseline {res['baseline']} (threshold {100 * res['threshold']:.0f} %):")
        for c in res.get("comparison", []):
            if not c["comparable"]:
                L.append(f"    {c['case']} {c['threads']} thr: not comparable ({c.get('why', 'particles, steps or warm-up differ')})")
                continue
            L.append(f"    {c['case']:22s} {c['threads']} thr  {1e3 * c['old_step_s']:8.2f} -> {1e3 * c['new_step_s']:8.2f} ms/step "
                     f"({100 * c['change']:+.1f} %)  load {c['old_loadavg_1min']} -> {c['new_loadavg_1min']}"
                     + ("   <-- REGRESSION" if c["flag"] else ""))
    else:
        L.append("  no baseline: nothing to compare")
    if res.get("regressions"):
        L.append(f"  {len(res['regressions'])} case(s) more than {100 * res['threshold']:.0f} % slower than the baseline")
    return "\n".join(L)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--full", action="store_true", help="more steps and repeats, and a larger 2D case")
    p.add_argument("--cases", nargs="+", default=None, help=f"subset of {list(CASES) + list(FULL_CASES)}")
    p.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    p.add_argument("--repeats", type=int, default=None, help="interleaved repeats (default 3, --full 5)")
    p.add_argument("--threshold", type=float, default=0.10, help="slow-down that is flagged (default 0.10)")
    p.add_argument("--baseline", default=None, help="suite JSON to compare with (default: the latest earlier one)")
    p.add_argument("--fail-on-regression", action="store_true", help="exit 1 when a case is flagged")
    p.add_argument("--no-roofline", action="store_true", help="skip roofline.py (peak, stages)")
    p.add_argument("--peak-from", metavar="JSON", nargs="+", help="roofline.py --peak-from: the machine peak of an earlier "
                   "(quiet-machine) roofline/peak JSON instead of measuring it under the current load")
    p.add_argument("--no-memory", action="store_true", help="skip the memory-per-particle runs")
    p.add_argument("--results-dir", default=str(HERE / "results"))
    p.add_argument("--workdir", default=None, help="run directories (default: a temporary folder)")
    p.add_argument("--timeout", type=float, default=900, help="seconds per solver process")
    p.add_argument("--replot", metavar="JSON")
    p.add_argument("--worker", nargs=5, metavar=("SCENE", "OVERRIDES", "OUT", "STEPS", "RESTART"),
                   help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        worker(a.worker[0], a.worker[1], a.worker[2], int(a.worker[3]), a.worker[4] == "1")
        return 0
    if a.replot:
        res = json.loads(Path(a.replot).read_text())
        print("\n".join(plot(res, Path(a.replot).with_suffix(""))))
        print(report(res))
        return 0
    mode = "full" if a.full else "default"
    cases = dict(CASES, **(FULL_CASES if a.full else {}))
    if a.cases:
        cases = {k: v for k, v in dict(CASES, **FULL_CASES).items() if k in a.cases}
    skipped = {k: f"missing {v['needs']}" for k, v in cases.items() if "needs" in v and not Path(v["needs"]).exists()}
    cases = {k: v for k, v in cases.items() if k not in skipped}
    if not a.full:
        skipped.update({k: "--full only" for k, v in cases.items() if v["steps"][0] is None})
        cases = {k: v for k, v in cases.items() if v["steps"][0] is not None}
    repeats = a.repeats or (5 if a.full else 3)
    results = Path(a.results_dir)
    results.mkdir(parents=True, exist_ok=True)
    sha, dirty = commit()
    now = dt.datetime.now()
    stamp = f"{now:%Y%m%d}_{sha}"
    out = results / f"suite_{stamp}.json"
    if out.exists():  # a second run of the day on the same commit
        stamp = f"{now:%Y%m%d_%H%M%S}_{sha}"
        out = results / f"suite_{stamp}.json"
    work = Path(a.workdir or tempfile.mkdtemp(prefix="airblast_suite_"))
    work.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    res = {"stamp": stamp, "date": f"{now:%Y-%m-%d}", "created": now.isoformat(timespec="seconds"),
           "commit": sha, "dirty": dirty, "mode": mode, "threads": a.threads, "repeats": repeats,
           "threshold": a.threshold, "cpu_count": os.cpu_count(), "cpu_arch": cpu_arch(), "loadavg_before": loadavg(),
           "skipped": skipped, "python": sys.version.split()[0]}
    print(f"suite {stamp}: {list(cases)} x threads {a.threads} x {repeats} repeats"
          + (f"; skipped {skipped}" if skipped else ""), flush=True)
    res["cases"] = run_cases(cases, a.threads, repeats, a.full, work, a.timeout)
    res["memory"] = [] if a.no_memory else memory_per_particle(res["cases"], work, a.timeout)
    rf = None
    if not a.no_roofline:
        rf_json = results / f"suite_{stamp}_roofline.json"
        rf = run_roofline(list(cases), a.threads, a.full, rf_json, 4 * a.timeout,
                          a.peak_from)
        res["roofline_json"] = rf_json.name if rf else None
    res["stages"] = stage_table(rf)
    if rf and rf.get("peak"):
        res["peak"] = rf["peak"]["threads"]
        res["pass_fractions"] = [
            {"case": c["case"], "threads": int(t), "pass": pn, "pairs_per_s": pd["pairs_per_s"],
             "flops_per_pair": pd["flops"], "flops_per_s": pd["flops_per_s"], **pd.get("fraction", {})}
            for c in rf["cases"] for t, tr in c.get("threads", {}).items() for pn, pd in tr["passes"].items()]
    base = Path(a.baseline) if a.baseline else find_baseline(results, mode, out)
    res["baseline"] = str(base) if base else None
    if base:
        res["comparison"], res["regressions"] = compare(res, json.loads(base.read_text()), a.threshold)
    else:
        res["comparison"], res["regressions"] = [], []
    res["loadavg_after"] = loadavg()
    res["suite_s"] = time.perf_counter() - t0
    out.write_text(json.dumps(res, indent=1))
    res["plots"] = [Path(x).name for x in plot(res, out.with_suffix(""))]
    out.write_text(json.dumps(res, indent=1))
    print(report(res))
    print(f"wrote {out} ({res['suite_s']:.0f} s)")
    return 1 if (a.fail_on_regression and res["regressions"]) else 0


if __name__ == "__main__":
    sys.exit(main())
