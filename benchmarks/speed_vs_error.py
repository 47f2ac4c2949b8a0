"""Speed against error for the validation cases: each case at its three resolutions
(`airblast validate CASE --convergence`, whole commands), then a JSON table and two
PNG plots: error against wall time per case, and throughput against particle count.

    python benchmarks/speed_vs_error.py [--cases taylor-green shear-wave ...] [--threads 2]
    python benchmarks/speed_vs_error.py --replot benchmarks/results/speed_vs_error_<stamp>.json

Not a test: timings depend on the machine and its load (quote the load with them).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_CASES = ["taylor-green", "shear-wave", "poiseuille", "open-channel"]


def run_case(airblast: str, case: str, threads: int, work: Path, reuse: bool = False) -> list[dict]:
    out = work / case
    if not (reuse and (out / "convergence.json").exists()):
        cmd = [airblast, "--threads", str(threads), "validate", case, "--convergence", "--quiet",
               "--out", str(out)]
        subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)
    rows = []
    for d in sorted(out.glob("res_*"), key=lambda p: int(p.name[4:])):
        r = json.loads((d / "result.json").read_text())
        main = json.loads((out / "convergence.json").read_text())["error"]
        rows.append({"case": case, "resolution": r["resolution"], "n_particles": r["n_particles"],
                     "n_steps": r["n_steps"], "wall_s": r["wall_s"],
                     "particle_steps_per_s": r["particle_steps_per_s"],
                     "pairs_per_s": r["metrics"].get("pair_evaluations_per_s"),
                     "error_name": main, "error": r["metrics"].get(main), "passed": r["passed"]})
    return rows


def plot(rows: list[dict], stem: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for case in sorted({r["case"] for r in rows}):
        rr = [r for r in rows if r["case"] == case and r["wall_s"] and r["error"]]
        ax.loglog([r["wall_s"] for r in rr], [r["error"] for r in rr], "o-", label=f"{case} ({rr[0]['error_name']})" if rr else case)
    ax.set_xlabel("wall time of the time loop [s]")
    ax.set_ylabel("error against the reference")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.savefig(f"{stem}_error_vs_time.png", dpi=110, bbox_inches="tight")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for case in sorted({r["case"] for r in rows}):
        rr = [r for r in rows if r["case"] == case and r["particle_steps_per_s"]]
        ax.semilogx([r["n_particles"] for r in rr], [r["particle_steps_per_s"] for r in rr], "o-", label=case)
    ax.set_xlabel("particles")
    ax.set_ylabel("particle-steps / s")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.savefig(f"{stem}_throughput.png", dpi=110, bbox_inches="tight")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", nargs="+", default=DEFAULT_CASES)
    p.add_argument("--threads", type=int, default=2)
    beside = Path(sys.executable).parent / "airblast"  # the console script of this environment
    p.add_argument("--airblast", default=str(beside) if beside.exists() else (shutil.which("airblast") or "airblast"))
    p.add_argument("--workdir", default="/tmp/airblast_speed_vs_error")
    p.add_argument("--replot", default=None, help="redo the plots from a saved JSON")
    p.add_argument("--reuse", action="store_true", help="use WORKDIR/<case>/ convergence runs already there")
    a = p.parse_args(argv)
    if a.replot:
        rows = json.loads(Path(a.replot).read_text())["rows"]
        plot(rows, Path(a.replot).with_suffix(""))
        return 0
    stamp = dt.datetime.now().strftime("%Y%m%d")
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=HERE).stdout.strip() or "nogit"
    rows = []
    load = os.getloadavg()[0]
    for case in a.cases:
        rows += run_case(a.airblast, case, a.threads, Path(a.workdir), a.reuse)
    stem = HERE / "results" / f"speed_vs_error_{stamp}_{commit}"
    stem.parent.mkdir(parents=True, exist_ok=True)
    (stem.with_suffix(".json")).write_text(json.dumps(
        {"commit": commit, "threads": a.threads, "load_avg_at_start": load, "rows": rows}, indent=2))
    plot(rows, stem)
    for r in rows:
        print(f"{r['case']:14s} N={r['resolution']:4d} n={r['n_particles']} {r['error_name']}={r['error']} "
              f"wall={r['wall_s']} ps/s={r['particle_steps_per_s']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
