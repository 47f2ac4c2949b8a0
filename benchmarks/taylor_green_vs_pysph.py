#!/usr/bin/env python3
"""Side-by-side speed-vs-error benchmark: airblast against PySPH 1.0b2 on the 2D Taylor-Green vortex.

Both codes are run as whole commands (no airblast internals are imported):

* airblast: ``airblast --threads T validate taylor-green --resolution NX --out DIR [--no-shifting]``,
  read from ``DIR/result.json`` (``wall_s``: time loop, compile excluded; ``metrics.linf_max_velocity``
  and ``metrics.l1_velocity`` at t = 0.5; see docs/data-format.md);
* PySPH: ``OMP_NUM_THREADS=T python -m pysph.examples.taylor_green --openmp --scheme S
  --kernel QuinticSpline --nx NX --tf 0.5 -q -d DIR``, read from ``DIR/results.npz`` (t, linf, l1, ...),
  ``DIR/taylor_green.info`` (``cpu_time``: the time-stepping loop) and the last output file
  (``solver_data.count``: the number of steps). PySPH compiles generated code into ``$HOME/.pysph``;
  HOME points at a scratch folder and one untimed warm-up per scheme precedes the timed runs.

Runs are interleaved (repeat r runs every configuration at every nx before repeat r+1, the order rotated
each repeat) and medians over ``--repeats`` are quoted. ``/proc/loadavg`` is recorded before every run:
the machines are shared, and two OpenMP/Numba threads collapse when another process holds a core.

Writes ``benchmarks/results/taylor_green_<date>_<shortcommit>.json`` and two PNGs beside it:
``..._pareto.png`` (linf at t = 0.5 against loop wall time, Pareto front per code) and
``..._throughput.png`` (particle-steps/s against particle count).

Usage::

    /work/venv/bin/python benchmarks/taylor_green_vs_pysph.py                       # nx 50 100, 3 repeats
    ... --nx 25 50 100 --repeats 5
    ... --codes pysph                    # PySPH half only (e.g. while airblast validate is not ready)
    ... --replot benchmarks/results/taylor_green_20261213_747979a.json             # plots/ratios again
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
DEFAULT_AIRBLAST = "/work/venv/bin/airblast"
DEFAULT_PYSPH_PYTHON = "/work/pysph-venv/bin/python"

#: configuration name -> (code, scheme label, extra CLI flags)
AIRBLAST_VARIANTS = {
    "shifting": [],            # the case's default scene (particle shifting on)
    "no-shifting": ["--no-shifting"],
}
PYSPH_SCHEMES = ("edac", "wcsph")


# ----------------------------------------------------------------------------------------- helpers
def loadavg() -> list[float]:
    try:
        return [float(x) for x in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        return []


def git_info() -> dict:
    def g(*a):
        try:
            return subprocess.run(["git", *a], cwd=REPO, capture_output=True, text=True,
                                  check=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return ""
    return {"commit": g("rev-parse", "HEAD"), "short": g("rev-parse", "--short", "HEAD") or "nogit",
            "dirty": bool(g("status", "--porcelain", "--untracked-files=no"))}


def run_cmd(cmd: list[str], env: dict, log: Path, timeout: float) -> tuple[int, float]:
    """Run one whole command, stdout+stderr to ``log``; return (exit code, command wall seconds)."""
    log.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        fh.write("$ " + " ".join(cmd) + "\n")
        fh.flush()
        proc = subprocess.Popen(cmd, env=env, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
            fh.write(f"\n[benchmark] timed out after {timeout} s\n")
        except BaseException:  # Ctrl-C / SIGTERM: never leave the solver running on a shared machine
            proc.kill()
            proc.wait()
            raise
    return rc, time.perf_counter() - t0


def _value_at(t, y, t_target):
    """y at the sample nearest t_target (PySPH writes an output at exactly tf)."""
    i = min(range(len(t)), key=lambda k: abs(float(t[k]) - t_target))
    return float(t[i]), float(y[i])


# ------------------------------------------------------------------------------------------ runners
class Bench:
    def __init__(self, a: argparse.Namespace):
        self.a = a
        self.work = Path(a.workdir or tempfile.mkdtemp(prefix="tg_bench_"))
        self.work.mkdir(parents=True, exist_ok=True)
        self.pysph_home = Path(a.pysph_home)
        self.pysph_home.mkdir(parents=True, exist_ok=True)
        self.airblast_quiet = False

    # ---- airblast
    def airblast_env(self) -> dict:
        env = dict(os.environ)
        env["NUMBA_NUM_THREADS"] = str(self.a.threads)
        env["OMP_NUM_THREADS"] = str(self.a.threads)
        return env

    def airblast_available(self) -> str | None:
        """None when `airblast validate taylor-green` can be run, else the reason."""
        exe = self.a.airblast
        if not (Path(exe).exists() or shutil.which(exe)):
            return f"{exe} not found"
        p = subprocess.run([exe, "validate", "--help"], capture_output=True, text=True,
                           env=self.airblast_env())
        if p.returncode != 0:
            return "airblast validate --help failed: " + (p.stderr.strip().splitlines() or ["?"])[-1]
        self.airblast_quiet = "--quiet" in p.stdout
        return None

    def airblast_cmd(self, variant: str, nx: int, out: Path) -> list[str]:
        cmd = [self.a.airblast, "--threads", str(self.a.threads), "validate", "taylor-green",
               "--resolution", str(nx), "--out", str(out), *AIRBLAST_VARIANTS[variant]]
        if self.airblast_quiet:
            cmd.append("--quiet")
        return cmd

    def run_airblast(self, variant: str, nx: int, tag: str) -> dict:
        out = self.work / f"airblast_{variant}_nx{nx}_{tag}"
        shutil.rmtree(out, ignore_errors=True)
        cmd = self.airblast_cmd(variant, nx, out)
        load = loadavg()
        rc, cmd_s = run_cmd(cmd, self.airblast_env(), out.with_suffix(".log"), self.a.timeout)
        rec = {"code": "airblast", "scheme": variant, "nx": nx, "rc": rc, "command_s": cmd_s,
               "loadavg_before": load, "cmd": " ".join(cmd), "dir": str(out)}
        try:
            r = json.loads((out / "result.json").read_text())
        except (OSError, ValueError) as e:
            rec["error"] = f"no result.json ({e}); see {out.with_suffix('.log')}"
            return rec
        m = r.get("metrics", {})
        l1 = m.get("l1_velocity")
        if l1 is None:
            l1 = next((v for k, v in m.items() if k.startswith("l1") and isinstance(v, (int, float))), None)
        rec.update({"particles": r.get("n_particles"), "steps": r.get("n_steps"),
                    "loop_s": r.get("wall_s"), "particle_steps_per_s": r.get("particle_steps_per_s"),
                    "linf": m.get("linf_max_velocity"), "l1": l1, "t_end": m.get("t_end"),
                    "passed": r.get("passed")})
        if rec["particle_steps_per_s"] is None and rec["loop_s"]:
            rec["particle_steps_per_s"] = rec["particles"] * rec["steps"] / rec["loop_s"]
        return rec

    # ---- PySPH
    def pysph_env(self) -> dict:
        env = dict(os.environ)
        env["HOME"] = str(self.pysph_home)
        env["OMP_NUM_THREADS"] = str(self.a.threads)
        env.setdefault("MPLBACKEND", "Agg")
        return env

    def pysph_available(self) -> str | None:
        p = subprocess.run([self.a.pysph_python, "-c", "import pysph, matplotlib; print(pysph.__version__)"],
                           capture_output=True, text=True, env=self.pysph_env())
        if p.returncode != 0:
            return "cannot import pysph/matplotlib in " + self.a.pysph_python
        self.pysph_version = p.stdout.strip()
        return None

    def pysph_cmd(self, scheme: str, nx: int, out: Path, tf: float) -> list[str]:
        return [self.a.pysph_python, "-m", "pysph.examples.taylor_green", "--openmp", "--scheme", scheme,
                "--kernel", "QuinticSpline", "--nx", str(nx), "--tf", repr(tf), "-q", "-d", str(out)]

    def run_pysph(self, scheme: str, nx: int, tag: str, tf: float | None = None) -> dict:
        tf = self.a.tf if tf is None else tf
        out = self.work / f"pysph_{scheme}_nx{nx}_{tag}"
        shutil.rmtree(out, ignore_errors=True)
        cmd = self.pysph_cmd(scheme, nx, out, tf)
        load = loadavg()
        log = out.parent / (out.name + ".log")
        rc, cmd_s = run_cmd(cmd, self.pysph_env(), log, self.a.timeout)
        rec = {"code": "pysph", "scheme": scheme, "nx": nx, "rc": rc, "command_s": cmd_s,
               "loadavg_before": load, "cmd": " ".join(cmd), "dir": str(out),
               "particles": nx * nx}
        try:
            import numpy as np
            info = json.loads((out / "taylor_green.info").read_text())
            res = np.load(out / "results.npz")
            outs = sorted(out.glob("taylor_green_*.npz"))
            sd = np.load(outs[-1], allow_pickle=True)["solver_data"].item()
        except Exception as e:  # noqa: BLE001 - any missing/garbled file means a failed run
            rec["error"] = f"missing PySPH output ({e!r}); see {log}"
            return rec
        steps = int(sd["count"])
        t_end, linf = _value_at(res["t"], res["linf"], tf)
        _, l1 = _value_at(res["t"], res["l1"], tf)
        loop = float(info["cpu_time"])
        rec.update({"steps": steps, "loop_s": loop, "particle_steps_per_s": nx * nx * steps / loop,
                    "linf": linf, "l1": l1, "t_end": t_end, "dt": float(sd["dt"]),
                    "completed": info.get("completed"),
                    "compiled_in_run": "Compiling code at" in (out / "taylor_green.log").read_text()})
        if not self.a.keep_output:
            for f in outs[1:-1]:
                f.unlink(missing_ok=True)
        return rec


# ---------------------------------------------------------------------------------------- analysis
def summarize(runs: list[dict]) -> tuple[list[dict], list[dict]]:
    groups: dict[tuple, list[dict]] = {}
    for r in runs:
        if r.get("warmup") or r.get("error") or r.get("loop_s") is None:
            continue
        groups.setdefault((r["code"], r["scheme"], r["nx"]), []).append(r)
    table = []
    for (code, scheme, nx), rs in sorted(groups.items()):
        med = lambda k: statistics.median(x[k] for x in rs if x.get(k) is not None)  # noqa: E731
        loops = [x["loop_s"] for x in rs]
        table.append({"code": code, "scheme": scheme, "nx": nx, "particles": rs[0]["particles"],
                      "steps": rs[0]["steps"], "repeats": len(rs),
                      "loop_s": med("loop_s"), "loop_s_min": min(loops), "loop_s_max": max(loops),
                      "command_s": med("command_s"),
                      "particle_steps_per_s": med("particle_steps_per_s"),
                      "linf": med("linf"), "l1": med("l1") if any(x.get("l1") is not None for x in rs) else None,
                      "t_end": rs[0].get("t_end")})
    ratios = []
    for a in (t for t in table if t["code"] == "airblast"):
        for p in (t for t in table if t["code"] == "pysph" and t["nx"] == a["nx"]):
            ratios.append({"nx": a["nx"], "airblast": a["scheme"], "pysph": p["scheme"],
                           "throughput_ratio": a["particle_steps_per_s"] / p["particle_steps_per_s"],
                           "time_to_solution_ratio": a["loop_s"] / p["loop_s"],
                           "command_time_ratio": a["command_s"] / p["command_s"],
                           "linf_ratio": (a["linf"] / p["linf"]) if a["linf"] and p["linf"] else None})
    return table, ratios


def pareto(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Non-dominated points (smaller time and smaller error are better), sorted by time."""
    front, best = [], float("inf")
    for x, y in sorted(points):
        if y < best:
            front.append((x, y))
            best = y
    return front


def plot(table: list[dict], stem: Path, title: str, tf: float = 0.5) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"airblast": "tab:red", "pysph": "tab:blue"}
    markers = {"shifting": "o", "no-shifting": "s", "edac": "^", "wcsph": "v"}
    files = []

    fig, ax = plt.subplots(figsize=(7, 5))
    for code in ("airblast", "pysph"):
        rows = [t for t in table if t["code"] == code and t["linf"]]
        for t in rows:
            ax.loglog(t["loop_s"], t["linf"], markers.get(t["scheme"], "x"), color=colors[code], ms=8)
            ax.annotate(f'{t["scheme"]} {t["nx"]}', (t["loop_s"], t["linf"]), fontsize=7,
                        xytext=(4, 3), textcoords="offset points")
        fr = pareto([(t["loop_s"], t["linf"]) for t in rows])
        if fr:
            ax.loglog(*zip(*fr), "-", color=colors[code], alpha=0.6, label=f"{code} Pareto front")
    ax.set_xlabel("time-loop wall time [s] (median)")
    ax.set_ylabel(r"$L_\infty$ error of max|v| at t = %g" % tf)
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    f = stem.with_name(stem.name + "_pareto.png")
    fig.tight_layout()
    fig.savefig(f, dpi=120)
    plt.close(fig)
    files.append(str(f))

    fig, ax = plt.subplots(figsize=(7, 5))
    for code in ("airblast", "pysph"):
        for scheme in sorted({t["scheme"] for t in table if t["code"] == code}):
            rows = sorted((t for t in table if t["code"] == code and t["scheme"] == scheme),
                          key=lambda t: t["particles"])
            ax.loglog([t["particles"] for t in rows], [t["particle_steps_per_s"] for t in rows],
                      markers.get(scheme, "x") + "-", color=colors[code], label=f"{code} {scheme}")
    ax.set_xlabel("particles")
    ax.set_ylabel("particle-steps / s (median)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    f = stem.with_name(stem.name + "_throughput.png")
    fig.tight_layout()
    fig.savefig(f, dpi=120)
    plt.close(fig)
    files.append(str(f))
    return files


def print_report(table: list[dict], ratios: list[dict]) -> None:
    print(f'{"code":9s} {"scheme":12s} {"nx":>4s} {"particles":>9s} {"steps":>6s} {"loop s":>8s} '
          f'{"(min-max)":>15s} {"cmd s":>7s} {"p-steps/s":>9s} {"linf":>8s} {"l1":>8s}')
    for t in table:
        l1 = f'{t["l1"]:.2e}' if t["l1"] is not None else "-"
        print(f'{t["code"]:9s} {t["scheme"]:12s} {t["nx"]:4d} {t["particles"]:9d} {t["steps"]:6d} '
              f'{t["loop_s"]:8.2f} {t["loop_s_min"]:7.2f}-{t["loop_s_max"]:<7.2f} {t["command_s"]:7.1f} '
              f'{t["particle_steps_per_s"]:9.2e} {t["linf"]:8.2e} {l1:>8s}')
    if ratios:
        print("\nairblast / PySPH at equal nx (>1 throughput = airblast faster; <1 time = airblast faster)")
        for r in ratios:
            li = f'{r["linf_ratio"]:.2f}' if r["linf_ratio"] is not None else "-"
            print(f'  nx {r["nx"]:4d}  airblast {r["airblast"]:12s} vs pysph {r["pysph"]:6s}: '
                  f'throughput x{r["throughput_ratio"]:.2f}, loop time x{r["time_to_solution_ratio"]:.2f}, '
                  f'command time x{r["command_time_ratio"]:.2f}, linf x{li}')


# -------------------------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--nx", type=int, nargs="+", default=[50, 100], help="resolutions (default 50 100)")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per configuration (default 3)")
    p.add_argument("--threads", type=int, default=2, help="threads for both codes (default 2)")
    p.add_argument("--tf", type=float, default=0.5,
                   help="PySPH final time (default 0.5; airblast's case always runs to its own t_end, 0.5)")
    p.add_argument("--codes", nargs="+", choices=("airblast", "pysph"), default=["airblast", "pysph"])
    p.add_argument("--pysph-schemes", nargs="+", default=list(PYSPH_SCHEMES))
    p.add_argument("--airblast-variants", nargs="+", choices=list(AIRBLAST_VARIANTS),
                   default=list(AIRBLAST_VARIANTS))
    p.add_argument("--airblast", default=DEFAULT_AIRBLAST, help=f"airblast console script ({DEFAULT_AIRBLAST})")
    p.add_argument("--pysph-python", default=DEFAULT_PYSPH_PYTHON,
                   help=f"python of the PySPH virtualenv ({DEFAULT_PYSPH_PYTHON})")
    p.add_argument("--pysph-home", default="/tmp/pysph_home", help="HOME for PySPH (its ~/.pysph build cache)")
    p.add_argument("--workdir", default=None, help="where run outputs go (default: a new temp folder)")
    p.add_argument("--results-dir", default=str(HERE / "results"))
    p.add_argument("--timeout", type=float, default=3600, help="seconds per command (default 3600)")
    p.add_argument("--no-warmup", action="store_true", help="skip the untimed warm-up runs")
    p.add_argument("--keep-output", action="store_true", help="keep every PySPH output file")
    p.add_argument("--replot", metavar="JSON", help="only re-make table, ratios and plots from a results file")
    a = p.parse_args(argv)

    if a.replot:
        path = Path(a.replot)
        data = json.loads(path.read_text())
        data["table"], data["ratios"] = summarize(data["runs"])
        path.write_text(json.dumps(data, indent=1))
        print_report(data["table"], data["ratios"])
        data["plots"] = plot(data["table"], path.with_suffix(""), data.get("title", path.stem),
                             data.get("settings", {}).get("tf", 0.5))
        path.write_text(json.dumps(data, indent=1))
        return 0

    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))   # so run_cmd's clean-up runs
    b = Bench(a)
    notes = []
    codes = list(a.codes)
    if "airblast" in codes:
        why = b.airblast_available()
        if why:
            print(f"[benchmark] airblast skipped: {why}", file=sys.stderr)
            notes.append(f"airblast skipped: {why}")
            codes.remove("airblast")
    if "pysph" in codes:
        why = b.pysph_available()
        if why:
            print(f"[benchmark] PySPH skipped: {why}", file=sys.stderr)
            notes.append(f"PySPH skipped: {why}")
            codes.remove("pysph")
    if not codes:
        return 1

    configs = []
    if "airblast" in codes:
        configs += [("airblast", v) for v in a.airblast_variants]
    if "pysph" in codes:
        configs += [("pysph", s) for s in a.pysph_schemes]

    g = git_info()
    now = _dt.datetime.now()
    out_dir = Path(a.results_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = out_dir / f"taylor_green_{now:%Y%m%d}_{g['short']}"
    jpath = stem.with_suffix(".json")
    title = (f"Taylor-Green Re=100, t={a.tf}, {a.threads} threads, {platform.node()} "
             f"({os.cpu_count()} cores), airblast {g['short']}{'+dirty' if g['dirty'] else ''} vs PySPH "
             f"{getattr(b, 'pysph_version', '-')}")
    data = {"title": title, "date": now.isoformat(timespec="seconds"), "git": g,
            "host": {"node": platform.node(), "cpu_count": os.cpu_count(), "machine": platform.machine(),
                     "python": sys.version.split()[0]},
            "settings": {"nx": a.nx, "repeats": a.repeats, "threads": a.threads, "tf": a.tf,
                         "configs": configs, "pysph_kernel": "QuinticSpline", "pysph_home": str(b.pysph_home),
                         "pysph_version": getattr(b, "pysph_version", None), "workdir": str(b.work)},
            "definitions": {
                "loop_s": "time-stepping loop wall time: airblast result.json wall_s; PySPH .info cpu_time",
                "command_s": "wall time of the whole command (start-up, compile, post-processing included)",
                "particle_steps_per_s": "particles x steps / loop_s (PySPH: nx^2 fluid particles)",
                "linf": "|max|v| - U exp(-8 pi^2 t/Re)| / (U exp(-8 pi^2 t/Re)) at t = tf",
                "l1": "mean|v - v_exact| / mean|v_exact| at t = tf",
                "medians": "table values are medians over the timed repeats; warm-ups excluded"},
            "notes": notes, "runs": [], "table": [], "ratios": []}

    def save():
        data["table"], data["ratios"] = summarize(data["runs"])
        jpath.write_text(json.dumps(data, indent=1))

    def one(code, scheme, nx, tag, **kw):
        print(f"[benchmark] {tag:>7s}: {code} {scheme} nx={nx} (load {loadavg()[:1]}) ...", flush=True)
        rec = b.run_airblast(scheme, nx, tag) if code == "airblast" else b.run_pysph(scheme, nx, tag, **kw)
        if not rec.get("error") and rec.get("t_end") is not None and abs(rec["t_end"] - kw.get("tf", a.tf)) > 1e-6 \
                and tag != "warmup":
            print(f"[benchmark]   note: {code} ended at t = {rec['t_end']:.4g}, not {a.tf}", flush=True)
        if rec.get("error"):
            print(f"[benchmark]   FAILED rc={rec['rc']}: {rec['error']}", flush=True)
        else:
            print(f"[benchmark]   loop {rec['loop_s']:.2f} s, command {rec['command_s']:.1f} s, "
                  f"{rec['particle_steps_per_s']:.3g} particle-steps/s, linf {rec['linf']:.3g}", flush=True)
        return rec

    if not a.no_warmup:
        # untimed: compiles PySPH's generated code per scheme and fills Numba's cache for airblast
        nxw = min(a.nx)
        for code, scheme in configs:
            rec = one(code, scheme, nxw, "warmup", **({"tf": min(a.tf, 0.01)} if code == "pysph" else {}))
            rec["warmup"] = True
            data["runs"].append(rec)
            save()

    for r in range(a.repeats):
        order = configs[r % len(configs):] + configs[:r % len(configs)]   # rotate to spread drift
        for nx in a.nx:
            for code, scheme in order:
                rec = one(code, scheme, nx, f"r{r}")
                rec["repeat"] = r
                data["runs"].append(rec)
                save()

    save()
    print()
    print_report(data["table"], data["ratios"])
    data["plots"] = plot(data["table"], stem, title, a.tf)
    jpath.write_text(json.dumps(data, indent=1))
    loads = [x["loadavg_before"][0] for x in data["runs"] if x.get("loadavg_before")]
    if loads and max(loads) > 0.5 * a.threads:
        print(f"\n[benchmark] WARNING: 1-min load average reached {max(loads):.1f} before a run: "
              "the machine was not quiet, timings are noisy (compare ratios of interleaved runs).")
    print(f"\n[benchmark] wrote {jpath}\n[benchmark] plots: {', '.join(data['plots'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
