"""Roofline-style estimate of the solver: the machine's measured peak (a Numba FMA loop,
a STREAM-like copy/triad), flops and bytes per pair interaction of each pass counted by
hand from the pass code, the pairs per second each pass reaches (timed in this process,
every stage of a step wrapped in a timer), and the fraction of peak that is.

    python benchmarks/roofline.py [--cases taylor-green-2d shear-wave-3d ...] [--threads 1 2]
                                  [--steps 4] [--repeats 3] [--no-peak] [--out FILE.json]
    python benchmarks/roofline.py --replot benchmarks/results/roofline_<stamp>.json

Writes benchmarks/results/roofline_<date>_<commit>.json and .png (arithmetic intensity
against flop/s, the machine's ceilings, each pass a point) unless --out names the JSON.
`benchmarks/run_suite.py` calls it for the per-stage times of its cases. Not a test:
timings depend on the machine and its load (the load average is stored with them).

How a stage is timed: the case is built in this process as `airblast solve` builds it
(pipeline.solve.prepare -> solver_config -> Domain.make_scheme -> PredictorCorrector),
and the scheme's pass functions (neighbour list, its `_fill_list` kernel, summation
density, density gradient, walls, surface tension, EOS, force pass, dt limits, permeable
boundaries) are replaced on the instance by timing wrappers; `integration` is a step's
time less its evaluation (predictor, corrector, continuity update, shifting, inflow /
outflow topology); `sort` is the cell sort amortised over `sort_every` steps; `io` is
one snapshot + one checkpoint write amortised over the case's output cadence. The first
evaluation (JIT, cache load) is not timed. Medians over repeats, thread counts
interleaved.

Flop and byte counts per pair (function `pair_model`; counted by hand from
solver/neighbours.py, solver/kernels.py, solver/terms/*.py, solver/scheme.py
make_force_pass). Conventions: add, sub, mul = 1 flop; div, sqrt and pow (libm call)
count 1 each and are listed apart (a div costs ~4-8 muls of throughput); negation,
floor, compares, integer index arithmetic = 0; products of loop invariants (2 delta h c)
are hoisted by LLVM and not counted per pair. The passes are compiled per dimension (a
2D pass does no third-component work) with fast-math 'arcp' (a division by the loop
constant h or W(dx) is a multiplication) and 'contract' (FMA: still counted as a mul and
an add). The kernel's branches (q < 2, q < 1) are weighted by the measured fraction of
pairs in them; wall / fluid / phase branches likewise.

  quintic dW/dr (kernels.quintic_dw):  q = r * (1/h) (mul); t3 = 3-q; -5 t3^4 (4 mul);
      [q<2: 2 add 4 mul]; [q<1: 2 add 4 mul]; norm*d*(1/h) (2 mul)
      = 1 + 2 f2 + 2 f1 add, 7 + 4 f2 + 4 f1 mul
  quintic W (kernels.quintic_w): 1 + 2 f2 + 2 f1 add, 6 + 5 f2 + 5 f1 mul
  separation / min_image: x_i - x_j per axis (1 add); a periodic axis folds only past
      L / 2 (a compare; the rare fold is not counted)
  fill_list counts per candidate: the sub-cells of its pruned stencil, counted by
  `_candidates` with the search's own geometry; "cand_per_pair" in the output.
  Per pair counts of each pass are printed for every case the script runs.
  (walls, surface tension and permeable-boundary passes are timed, not counted)

Bytes: "gathered" = the neighbour-indexed operands one pair loads (nbr[i, jj] and
every j-indexed array, each counted once per pair; loads of i-indexed data hoisted).
It is the traffic into the core if nothing stayed in registers: an upper bound, served
mostly by L1/L2 since cell-sorted neighbours are reused by ~30 (2D) to ~110 (3D) rows.
"compulsory" = each particle's arrays read and written once per pass plus the 4-byte
neighbour index per pair, divided by pairs: the DRAM traffic of a perfect cache, the
lower bound. Two arithmetic intensities follow; the roofline bound of a pass is
min(compute peak, AI x bandwidth) with the matching ceiling.

Ceilings: `vector FMA` = fastmath, AVX-512 FMA on 64 independent lanes per thread
(what the FPU can do); `scalar mul+add` = scalar arithmetic without FMA contraction
or vectorisation on 16 independent chains (the passes now contract some mul+add pairs
to FMA, so for them it is a lower bound of the scalar ceiling); `DRAM triad` / `cache triad` = a[i] = b[i] + s c[i] on 3 x 160 MB
and on 3 x 256 kB arrays (STREAM byte convention: 24 B per element, write-allocate
not counted).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba as nb
import numpy as np

from solver.neighbours import SUBCELLS

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

from cases import CASES  # noqa: E402  (benchmarks/cases.py; benchmarks/ is not a package)

DEFAULT_CASES = ["taylor-green-2d", "taylor-green-2d-large", "shear-wave-3d"]


# ------------------------------------------------------------------------------- machine
def loadavg() -> list[float]:
    try:
        return [float(x) for x in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        return []


def commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "nogit"


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "?"


def cpu_arch() -> str:
    """The microarchitecture Numba compiles for (LLVM's host CPU, e.g. znver3, znver4):
    "AMD EPYC" names several, and timings of two of them do not compare (the machines of
    this project have been both an AVX-512 and an AVX2-only EPYC)."""
    import llvmlite.binding as llvm
    try:
        llvm.initialize_native_target()
    except RuntimeError:
        pass
    return llvm.get_host_cpu_name()


@nb.njit(fastmath=True, parallel=True, cache=False)  # not cached: inspect_asm needs the build
def _fma_vector(n, a, b, nthr):
    """64 independent lanes per thread, x = x a + b: LLVM keeps them in 8 zmm registers
    and issues vfmadd...pd (checked in the assembly by `peak`)."""
    out = np.zeros(nthr)
    for t in nb.prange(nthr):
        acc = np.empty(64)
        for k in range(64):
            acc[k] = 1.0 + 1e-9 * k + t
        for _ in range(n):
            for k in range(64):
                acc[k] = acc[k] * a + b
        s = 0.0
        for k in range(64):
            s += acc[k]
        out[t] = s
    return out


@nb.njit(fastmath=False, parallel=True, cache=False)
def _fma_scalar(n, a, b, nthr):
    """16 independent scalar chains, compiled like the solver (fastmath=False): a mul and
    an add each (no contraction), vmulsd / vaddsd."""
    out = np.zeros(nthr)
    for t in nb.prange(nthr):
        x0 = 1.0 + t; x1 = 1.01 + t; x2 = 1.02 + t; x3 = 1.03 + t  # noqa: E702
        x4 = 1.04 + t; x5 = 1.05 + t; x6 = 1.06 + t; x7 = 1.07 + t  # noqa: E702
        y0 = 1.1 + t; y1 = 1.11 + t; y2 = 1.12 + t; y3 = 1.13 + t  # noqa: E702
        y4 = 1.14 + t; y5 = 1.15 + t; y6 = 1.16 + t; y7 = 1.17 + t  # noqa: E702
        for _ in range(n):
            x0 = x0 * a + b; x1 = x1 * a + b; x2 = x2 * a + b; x3 = x3 * a + b  # noqa: E702
            x4 = x4 * a + b; x5 = x5 * a + b; x6 = x6 * a + b; x7 = x7 * a + b  # noqa: E702
            y0 = y0 * a + b; y1 = y1 * a + b; y2 = y2 * a + b; y3 = y3 * a + b  # noqa: E702
            y4 = y4 * a + b; y5 = y5 * a + b; y6 = y6 * a + b; y7 = y7 * a + b  # noqa: E702
        out[t] = x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7 + y0 + y1 + y2 + y3 + y4 + y5 + y6 + y7
    return out


@nb.njit(parallel=True, fastmath=True, cache=True)
def _triad(a, b, c, s):
    for i in nb.prange(a.size):
        a[i] = b[i] + s * c[i]


@nb.njit(parallel=True, fastmath=True, cache=True)
def _copy(a, b):
    for i in nb.prange(a.size):
        a[i] = b[i]


def _best(f, args, reps: int, trials: int = 5) -> float:
    best = math.inf
    for _ in range(trials):
        t0 = time.perf_counter()
        for _ in range(reps):
            f(*args)
        best = min(best, (time.perf_counter() - t0) / reps)
    return best


def peak(threads: list[int]) -> dict:
    """Best of 5 (the least disturbed by other jobs) per measurement and thread count."""
    out = {"cpu": cpu_name(), "cpu_arch": cpu_arch(), "cores": os.cpu_count(), "loadavg_before": loadavg(), "threads": {}}
    a, b = 0.999999, 1e-7
    big = 20_000_000  # 3 x 160 MB, far beyond the L3
    small = 32_768  # 3 x 256 kB: cache resident
    arrs = {n: (np.zeros(n), np.ones(n), np.ones(n)) for n in (big, small)}
    for thr in threads:
        nb.set_num_threads(thr)
        _fma_vector(10, a, b, thr)
        _fma_scalar(10, a, b, thr)
        r = {}
        nv, ns = 40_000_000, 50_000_000
        r["vector_fma_flops"] = 2 * 64 * nv * thr / _best(_fma_vector, (nv, a, b, thr), 1, 3)
        r["scalar_muladd_flops"] = 2 * 16 * ns * thr / _best(_fma_scalar, (ns, a, b, thr), 1, 3)
        for n, tag, reps in ((big, "dram", 5), (small, "cache", 3000)):
            x, y, z = arrs[n]
            _triad(x, y, z, 3.0)
            _copy(x, y)
            r[f"{tag}_triad_Bps"] = 24 * n / _best(_triad, (x, y, z, 3.0), reps)
            r[f"{tag}_copy_Bps"] = 16 * n / _best(_copy, (x, y), reps)
        out["threads"][str(thr)] = r
    asm_v = _fma_vector.inspect_asm(_fma_vector.signatures[0])
    asm_s = _fma_scalar.inspect_asm(_fma_scalar.signatures[0])
    out["asm_check"] = {"vector_zmm_fma": len(re.findall(r"vfmadd\w*pd\s+%zmm", asm_v)),
                        "scalar_vmulsd": len(re.findall(r"vmulsd", asm_s)),
                        "scalar_any_fma": len(re.findall(r"vfmadd", asm_s))}
    out["loadavg_after"] = loadavg()
    return out


def merged_peak(paths: list[str]) -> tuple[dict, list]:
    """The per-metric maximum of the peaks in earlier JSONs (peak or roofline): on a
    shared machine each sample is a lower bound of what the hardware does."""
    peaks = [json.loads(Path(p).read_text())["peak"] for p in paths]
    peaks = [p for p in peaks if p]
    out = dict(peaks[0], threads={})
    for thr in peaks[0]["threads"]:
        ms = [p["threads"][thr] for p in peaks if thr in p["threads"]]
        out["threads"][thr] = {k: max(m[k] for m in ms) for k in ms[0]}
    src = [{"file": Path(p).name, "loadavg_before": q.get("loadavg_before")} for p, q in zip(paths, peaks)]
    return out, src


# ------------------------------------------------------------------------- flop model
def _kernel_dw(f1, f2):
    """quintic_dw with arcp: q = r * (1/h) and the final / h are multiplications."""
    return {"add": 1 + 2 * f2 + 2 * f1, "mul": 7 + 4 * f2 + 4 * f1}


def _kernel_w(f1, f2):
    return {"add": 1 + 2 * f2 + 2 * f1, "mul": 6 + 5 * f2 + 5 * f1}


def _kernel_w_beside_dw(f1, f2):
    """W from the (k - q)^4 powers dW/dr already made (kernels.quintic_w_dw): t p, the
    weights, the sum and the norm."""
    return {"add": f2 + f1, "mul": 2 + 2 * f2 + 2 * f1}


def _sep(dim):
    """x_i - x_j on each axis; min_image folds a periodic axis only past L / 2 (a compare,
    0 flops; the rare fold is not counted)."""
    return {"add": dim}


def _r2(dim):
    return {"mul": dim, "add": dim - 1}


def _acc(total: dict, part: dict, weight: float = 1.0) -> None:
    for k, v in part.items():
        total[k] = total.get(k, 0.0) + weight * v


def pair_model(pass_: str, dim: int, fr: dict, flags: dict) -> dict:
    """Operations and bytes per pair of one pass (see the module docstring), from the
    code of that pass compiled for ``dim`` (no work on absent components). ``fr``:
    measured fractions f1 (q < 1), f2 (q < 2), fw (neighbour fluid or wall), ns (no-slip
    neighbour), xp (other phase), wall_nbr (wall neighbour). Returns add, mul, div,
    sqrt, pow, flops, gathered bytes per pair, per-row bytes."""
    f1, f2 = fr["f1"], fr["f2"]
    c: dict = {}
    V = 8 * dim  # a vector of doubles
    if pass_ == "fill_list":  # neighbours._fill_list, per candidate of the pruned sub-cell rows
        _acc(c, _sep(dim))
        _acc(c, {"mul": dim, "add": dim})  # r2 += d*d
        gathered = 8 + V  # order[s] (int64), xs[s]
        # x_i, count, coord, offsets u; start[] twice per stencil row of 2 SUBCELLS + 1 cells
        row = V + 4 + 16 * (2 * SUBCELLS + 1) ** (dim - 1) + 8 * dim + V
        per_pair = 4  # nbr[i, cnt] store
    elif pass_ == "summation_density":  # terms.density.make_summation_density
        _acc(c, _sep(dim))
        _acc(c, _r2(dim))
        _acc(c, {"sqrt": 1})
        _acc(c, _kernel_w(f1, f2))
        _acc(c, {"add": 1})  # s += W
        gathered = 4 + V
        row = V + 8 + 4 + 16  # x_i, m_i, count; rho, vol written
        per_pair = 4
    elif pass_ == "density_gradient":  # terms.density.make_renormalised_density_gradient
        _acc(c, _sep(dim))
        _acc(c, _r2(dim))
        _acc(c, {"sqrt": 1})
        _acc(c, _kernel_dw(f1, f2))
        _acc(c, {"div": 1, "mul": 1})  # dw / r * vol_j
        _acc(c, {"add": 1, "mul": 1})  # dr = (rho_j - rho_i) gw
        _acc(c, {"mul": dim, "add": dim})  # g += dr d
        _acc(c, {"mul": 2 * 6, "add": 6} if dim == 3 else {"mul": 2 * 3, "add": 3})  # M -= d d gw
        gathered = 4 + 1 + V + 8 + 8  # nbr, kind_j, x_j, vol_j, rho_j
        row = 1 + 8 + V + 4 + V  # kind, rho, x, count; out written
        per_pair = 4
    elif pass_ == "force":  # scheme.make_force_pass, with the scene's switches
        CONT, SHIFT, VISC, MORRIS = flags["continuity"], flags["shifting"], flags["viscosity"], flags["morris"]
        _acc(c, _sep(dim))
        _acc(c, _r2(dim))
        _acc(c, {"sqrt": 1})
        _acc(c, _kernel_dw(f1, f2))
        if flags["viscosity"]:  # one reciprocal for 1/r and (rho_a + rho_b)(r2 + eta2)
            _acc(c, {"add": 2, "mul": 5, "div": 1})
        else:
            _acc(c, {"div": 1})  # gw = dw / r
        _acc(c, {"mul": dim, "add": dim - 1}, fr["wall_nbr"])  # which face of a wall particle
        _acc(c, {"add": 1, "mul": 1}, 1 - fr["xp"])  # eq 5a: -V_b (p_a + p_b)
        if flags["interface"]:  # Hu & Adams: -(p_a V_a^2 + p_b V_b^2) / V_a, p_a V_a^2 hoisted
            _acc(c, {"mul": 2, "add": 1, "div": 1}, fr["xp"])
        gathered = 4 + V + 8 + 8 + 1  # nbr, x_j, p_j, vol_j, kind_j
        row = 1 + 8 + 1 + V + 8 + 8 + 8 + 4 + V + V  # kind, rho, phase, v, p, vol, m, count, x; acc
        if flags["interface"]:
            gathered += 1  # phase_j
        if CONT or SHIFT:
            _acc(c, {"add": dim})  # u = v_a - v_b
            gathered += V
        if CONT:
            _acc(c, {"mul": dim + 3, "add": dim})  # rho_a V_b (u . d) gw; drho +=
            _acc(c, {"mul": 3, "add": 2}, fr["fw"])  # delta term (Molteni), drho +=
            _acc(c, {"mul": dim, "add": 2 * dim - 1}, fr["fw"])  # (grad rho_a + grad rho_b) . d
            _acc(c, {"mul": 3, "add": 1}, fr["fw"])  # delta h c V_b gsum gw, drho -=
            gathered += 8 + V * fr["fw"]  # rho_j, grad_rho_j
            row += V + 8  # grad_rho_i; drho written
        if VISC:
            ns = fr["ns"]
            _acc(c, {"add": dim}, ns)  # w = v_a - v~_b
            _acc(c, {"mul": 2, "add": 1}, ns)  # Szewc (eq 6) numerator rho_b mu_a + rho_a mu_b
            if MORRIS:
                _acc(c, {"mul": 5}, ns)  # 2 V_b mu_num r2 gw inv_den
                _acc(c, {"mul": dim, "add": dim}, ns)  # a += sm w
            else:
                _acc(c, {"mul": dim, "add": dim - 1}, ns)  # w . d
                _acc(c, {"mul": 4, "add": 1}, ns)  # K V_b mu_num (w.d) inv_den; s +=
            gathered += 1 + 1  # noslip_j, phase_j (mu table in L1)
            if not CONT:
                gathered += 8  # rho_j
            if flags["walls"]:
                gathered += V  # v_visc is its own array when walls exist
            row += 1 if not flags["interface"] else 0
        _acc(c, {"mul": 1 + dim, "add": dim})  # s *= gw; a += s d
        if SHIFT:
            _acc(c, _kernel_w_beside_dw(f1, f2))
            _acc(c, {"mul": 4, "add": 1})  # 1 + A (W / W(dx))^4 as two squarings (arcp: * 1/W(dx))
            _acc(c, {"mul": 2})  # cw = V_b gw sw
            _acc(c, {"mul": dim, "add": dim})  # gradC += cw d
            _acc(c, {"mul": 1})  # gv = -V_b gw
            _acc(c, {"mul": 2 * dim * dim, "add": dim * dim})  # gradv_lk += gv u_l d_k
            row += V + 8 * dim * dim  # gradc, gradv written
        per_pair = 4
    else:
        raise ValueError(pass_)
    for k in ("add", "mul", "div", "sqrt", "pow"):
        c.setdefault(k, 0.0)
    c["flops"] = c["add"] + c["mul"] + c["div"] + c["sqrt"] + c["pow"]
    c["gathered_bytes"] = gathered
    c["row_bytes"] = row
    c["per_pair_stream_bytes"] = per_pair
    return c


# ------------------------------------------------------------------------ case timing
class Timers:
    def __init__(self):
        self.t: dict[str, float] = {}

    def wrap(self, name, f):
        def timed(*a, **k):
            t0 = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                self.t[name] = self.t.get(name, 0.0) + time.perf_counter() - t0
        return timed


def _candidates(x, box, radius) -> np.ndarray:
    """Candidates per row that neighbours._fill_list examines: the cells of its pruned
    stencil (rows of sub-cells along the last axis whose gap in the other axes is under
    R, trimmed to the reach left), self excluded; the same geometry, in numpy."""
    from solver.neighbours import CellGrid, _gap
    n, dim = x.shape
    grid = CellGrid.fit(x, box, radius, SUBCELLS)
    cell, coord, _, u = grid.locate(x)
    per = grid.periodic
    occ = np.bincount(cell, minlength=int(np.prod(grid.ncell)))
    gap = np.vectorize(_gap.py_func)
    span, last = 2 * SUBCELLS + 1, dim - 1
    cand = np.zeros(n, np.int64)
    for row in range(span ** last):
        o, ok, base, g2 = row, np.ones(n, bool), np.zeros(n, np.int64), np.zeros(n)
        for k in range(last):
            dk = o % span - SUBCELLS
            o //= span
            ck = coord[:, k] + dk
            if per[k]:
                ck = (ck + grid.ncell[k]) % grid.ncell[k]
            else:
                ok &= (ck >= 0) & (ck < grid.ncell[k])
                ck = np.clip(ck, 0, grid.ncell[k] - 1)
            g2 += gap(dk, u[:, k], grid.cell_size[k]) ** 2
            base = base * grid.ncell[k] + ck
        ok &= g2 < radius**2
        rem = np.sqrt(np.maximum(radius**2 - g2, 0.0))
        for d in range(-SUBCELLS, SUBCELLS + 1):
            cl = coord[:, last] + d
            inside = ok & (gap(d, u[:, last], grid.cell_size[last]) < rem)
            if per[last]:
                cl = (cl + grid.ncell[last]) % grid.ncell[last]
            else:
                inside &= (cl >= 0) & (cl < grid.ncell[last])
                cl = np.clip(cl, 0, grid.ncell[last] - 1)
            cand += np.where(inside, occ[base * grid.ncell[last] + cl], 0)
    return cand - 1  # self


def _pair_stats(ps, nl, box, h, radius) -> dict:
    """Branch fractions of the pairs of the force pass (fluid rows), and the candidates
    the cell search examines per listed pair."""
    kind, count, nbr = ps.kind, nl.count, nl.nbr
    rows = np.nonzero(kind == 0)[0]
    cnt = count[rows].astype(np.int64)
    i = np.repeat(rows, cnt)
    j = nbr[rows][np.arange(nbr.shape[1])[None, :] < cnt[:, None]].astype(np.int64)
    d = ps.x[i] - ps.x[j]
    for k in range(ps.dim):
        if box.periodic[k]:
            d[:, k] -= box.length[k] * np.floor(d[:, k] / box.length[k] + 0.5)
    q = np.sqrt((d * d).sum(1)) / h
    cand = _candidates(ps.x, box, radius)
    n_pairs = int(count.sum())
    noslip = np.ones(ps.n, bool)  # (slip walls: none in these cases' walls)
    return {"f1": float((q < 1).mean()) if q.size else 0.0, "f2": float((q < 2).mean()) if q.size else 0.0,
            "fw": float((kind[j] <= 1).mean()) if j.size else 1.0,
            "ns": float(noslip[j].mean()) if j.size else 1.0,
            "xp": float((ps.phase[j] != ps.phase[i]).mean()) if j.size else 0.0,
            "wall_nbr": float((kind[j] == 1).mean()) if j.size else 0.0,
            "pairs": n_pairs, "fluid_row_pairs": int(cnt.sum()), "candidates": int(cand.sum()),
            "cand_per_pair": float(cand.sum() / max(n_pairs, 1)),
            "pairs_per_particle": n_pairs / ps.n, "neighbour_capacity": int(nbr.shape[1])}


def time_case(name: str, threads: list[int], steps: int, repeats: int) -> dict:
    import solver.neighbours as nbmod
    import solver.scheme as schmod
    from pipeline.scene import load_scene
    from pipeline.solve import prepare, solver_config
    from solver.integrator import PredictorCorrector
    from solver.neighbours import cell_order
    from solver.parallel.domain import Domain
    from solver.run import threads_for

    c = CASES[name]
    path, over, desc = ROOT / c["scene"], c["over"], c["about"]
    sc, ps, patches = prepare(load_scene(path, over), path)
    cfg = solver_config(sc, patches)
    dom = Domain(cfg)
    scheme = dom.make_scheme()
    integ = PredictorCorrector(scheme)
    T = Timers()
    for attr in ("density_pass", "density_gradient", "wall_state", "force_pass", "colour_gradient",
                 "curvature", "dt_limits", "neighbours", "evaluate"):
        if hasattr(scheme, attr):
            setattr(scheme, attr, T.wrap(attr, getattr(scheme, attr)))
    if scheme.boundaries is not None:
        scheme.boundaries.impose = T.wrap("boundaries", scheme.boundaries.impose)
    eos0, fill0 = schmod.apply_eos, nbmod._fill_list
    schmod.apply_eos = T.wrap("apply_eos", eos0)
    nbmod._fill_list = T.wrap("fill_list", fill0)
    try:
        ps.reorder(cell_order(ps.x, cfg.box, scheme.radius))
        scheme.time = 0.0
        ev = integ.start(ps)  # compiles / loads the JIT cache: not timed
        dt_, _ = scheme.dt(ev)
        ev = integ.step(ps, dt_)  # a first step too (the integrator's kernels)
        t_sim = dt_
        for k in range(c["warmup"]):  # untimed: the particles as a run has them (cases.py)
            if k % cfg.sort_every == 0:
                ps.reorder(cell_order(ps.x, cfg.box, scheme.radius))
            dt_, _ = scheme.dt(ev)
            scheme.time = t_sim + dt_
            ev = integ.step(ps, dt_)
            t_sim += dt_
        dt_, _ = scheme.dt(ev)
        stats = _pair_stats(ps, ev.nl, cfg.box, cfg.h, scheme.radius)
        per: dict[int, list[dict]] = {t: [] for t in threads}
        for rep in range(repeats):
            for thr in threads:  # interleaved
                nb.set_num_threads(thr)
                t0 = time.perf_counter()
                ps.reorder(cell_order(ps.x, cfg.box, scheme.radius))
                sort_s = time.perf_counter() - t0
                for _ in range(steps):
                    T.t.clear()
                    scheme.time = t_sim + dt_
                    t0 = time.perf_counter()
                    ev = integ.step(ps, dt_)
                    step_s = time.perf_counter() - t0
                    dt_, _ = scheme.dt(ev)
                    t_sim += dt_
                    rec = dict(T.t)
                    rec["step"] = step_s
                    rec["integration"] = step_s - rec.get("evaluate", 0.0)
                    rec["sort"] = sort_s / cfg.sort_every
                    rec["load1"] = loadavg()[0] if loadavg() else None
                    per[thr].append(rec)
        with tempfile.TemporaryDirectory() as tmp:
            state = {"time": t_sim, "step": 1, "dt": dt_, "dt0": dt_, "out_index": 1}
            t0 = time.perf_counter()
            dom.write_snapshot(Path(tmp) / "s.h5", ps, time=t_sim, step=1, dx=cfg.dx,
                               extra_fields=cfg.output_fields)
            snap_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            dom.write_checkpoint(Path(tmp) / "c.h5", ps, state)
            ckpt_s = time.perf_counter() - t0
            snap_bytes = (Path(tmp) / "s.h5").stat().st_size
    finally:
        schmod.apply_eos, nbmod._fill_list = eos0, fill0
    steps_per_output = max(cfg.output_interval / dt_, 1.0)
    io_per_step = snap_s / steps_per_output + ckpt_s / cfg.checkpoint_every
    dim = cfg.dim
    flags = {"continuity": scheme.continuity, "shifting": cfg.shifting is not None,
             "viscosity": bool(cfg.viscosity), "morris": cfg.viscosity_model == "morris",
             "walls": bool((ps.kind == 1).any()),
             "interface": len(cfg.phases.names) > 1 and cfg.interface_pressure != "eq5a",
             "delta": scheme.continuity and cfg.delta > 0, "surface_tension": bool(cfg.surface_tension)}
    # pairs each timed pass runs over
    pass_pairs = {"fill_list": stats["candidates"], "summation_density": stats["pairs"],
                  "density_gradient": stats["fluid_row_pairs"], "force": stats["fluid_row_pairs"]}
    timer_of = {"fill_list": "fill_list", "summation_density": "density_pass",
                "density_gradient": "density_gradient", "force": "force_pass"}
    n_fluid = int((ps.kind == 0).sum())
    out = {"case": name, "description": desc, "dim": dim, "n_particles": ps.n, "n_fluid": n_fluid,
           "flags": flags, "pair_stats": stats, "steps_per_repeat": steps, "repeats": repeats,
           "warmup_steps": c["warmup"],
           "dt": dt_, "threads_used_by_run": threads_for(ps.n),
           "io": {"snapshot_s": snap_s, "checkpoint_s": ckpt_s, "snapshot_bytes": snap_bytes,
                  "steps_per_output": steps_per_output, "checkpoint_every": cfg.checkpoint_every,
                  "io_s_per_step": io_per_step},
           "threads": {}}
    for thr, recs in per.items():
        keys = sorted({k for r in recs for k in r if k != "load1"})
        med = {k: statistics.median(r.get(k, 0.0) for r in recs) for k in keys}
        med["io"] = io_per_step
        passes = {}
        for p, tname in timer_of.items():
            if tname not in med or med[tname] <= 0:
                continue
            model = pair_model(p, dim, stats, flags)
            n_pairs = pass_pairs[p]
            rows = ps.n if p in ("fill_list", "summation_density") else n_fluid
            s = med[tname]
            pps = n_pairs / s
            comp_bytes = model["per_pair_stream_bytes"] + model["row_bytes"] * rows / max(n_pairs, 1)
            passes[p] = {"seconds": s, "pairs": n_pairs, "pairs_per_s": pps, **model,
                         "per": "candidate" if p == "fill_list" else "pair",
                         "compulsory_bytes": comp_bytes,
                         "flops_per_s": model["flops"] * pps,
                         "gathered_Bps": model["gathered_bytes"] * pps,
                         "compulsory_Bps": comp_bytes * pps,
                         "ai_gathered": model["flops"] / model["gathered_bytes"],
                         "ai_compulsory": model["flops"] / comp_bytes}
        n_pairs_eval = stats["pairs"] * (2 if flags["surface_tension"] is False else 4)
        out["threads"][str(thr)] = {
            "stage_s": med, "passes": passes,
            "step_s": med["step"],
            "particle_steps_per_s": ps.n / med["step"],
            "pairs_per_s": n_pairs_eval / med["step"],  # as RunStats counts them
            "loadavg": [r["load1"] for r in recs]}
    return out


def attach_fractions(res: dict, pk: dict | None) -> None:
    """Fraction of each ceiling that each pass reaches, at the same thread count."""
    if not pk:
        return
    for case in res["cases"]:
        for thr, tr in case.get("threads", {}).items():
            m = pk["threads"].get(thr)
            if not m:
                continue
            for p in tr["passes"].values():
                bound_dram = min(m["scalar_muladd_flops"], p["ai_compulsory"] * m["dram_triad_Bps"])
                bound_cache = min(m["scalar_muladd_flops"], p["ai_gathered"] * m["cache_triad_Bps"])
                p["fraction"] = {
                    "of_vector_fma_peak": p["flops_per_s"] / m["vector_fma_flops"],
                    "of_scalar_muladd_peak": p["flops_per_s"] / m["scalar_muladd_flops"],
                    "of_dram_bw (compulsory bytes)": p["compulsory_Bps"] / m["dram_triad_Bps"],
                    "of_cache_bw (gathered bytes)": p["gathered_Bps"] / m["cache_triad_Bps"],
                    "of_roofline_bound_scalar_dram": p["flops_per_s"] / bound_dram,
                    "of_roofline_bound_scalar_cache": p["flops_per_s"] / bound_cache,
                }


# ------------------------------------------------------------------------------ output
def plot(res: dict, png: Path, thr: str = "2") -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pk = res.get("peak")
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    ai = np.logspace(-2, 2.3, 200)
    if pk and thr in pk["threads"]:
        m = pk["threads"][thr]
        for key, lab, st in (("vector_fma_flops", "vector FMA peak (AVX-512)", "k-"),
                             ("scalar_muladd_flops", "scalar mul+add peak (as compiled)", "k--")):
            ax.plot(ai, np.minimum(m[key], ai * m["dram_triad_Bps"]), st, lw=1.2, label=f"{lab} {m[key] / 1e9:.0f} GF/s")
        ax.plot(ai, ai * m["dram_triad_Bps"], ":", color="C7", lw=1,
                label=f"DRAM triad {m['dram_triad_Bps'] / 1e9:.0f} GB/s")
        ax.plot(ai, np.minimum(m["vector_fma_flops"], ai * m["cache_triad_Bps"]), "-.", color="C7", lw=1,
                label=f"cache triad {m['cache_triad_Bps'] / 1e9:.0f} GB/s")
    marks = {"fill_list": "s", "summation_density": "^", "density_gradient": "D", "force": "o"}
    for ci, case in enumerate(res["cases"]):
        tr = case.get("threads", {}).get(thr)
        if not tr:
            continue
        for p, d in tr["passes"].items():
            col = f"C{ci}"
            ax.loglog(d["ai_compulsory"], d["flops_per_s"], marks[p], color=col, ms=7,
                      label=f"{case['case']}: {p}")
            ax.loglog(d["ai_gathered"], d["flops_per_s"], marks[p], color=col, ms=7, mfc="none")
            ax.plot([d["ai_gathered"], d["ai_compulsory"]], [d["flops_per_s"]] * 2, "-", color=col, lw=0.5, alpha=0.5)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("arithmetic intensity [flop / byte]  (filled: compulsory DRAM bytes, open: gathered operand bytes)")
    ax.set_ylabel("flop / s")
    ax.set_title(f"airblast passes, {thr} thread(s), {res['commit']} ({res['date']})", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6, loc="lower right", ncol=2)
    fig.savefig(png, dpi=110, bbox_inches="tight")
    plt.close(fig)


def table(res: dict) -> str:
    lines = []
    for case in res["cases"]:
        if "error" in case:
            lines.append(f"{case['case']}: ERROR {case['error']}")
            continue
        st = case["pair_stats"]
        lines.append(f"\n{case['case']}: {case['description']}; {case['n_particles']} particles, "
                     f"{st['pairs_per_particle']:.1f} pairs/particle, f(q<1) {st['f1']:.3f}, f(q<2) {st['f2']:.3f}, "
                     f"{st['cand_per_pair']:.2f} candidates/pair")
        lines.append(f"  {'pass':18s} {'add':>5s} {'mul':>5s} {'div':>4s} {'sqrt':>4s} {'pow':>3s} {'flops':>6s} "
                     f"{'gathB':>6s} {'compB':>6s}   thr  pairs/s   GF/s  %vecpk %sclpk  GB/s(comp) %DRAM")
        for thr, tr in case["threads"].items():
            for p, d in tr["passes"].items():
                f = d.get("fraction", {})
                lines.append(
                    f"  {p:18s} {d['add']:5.1f} {d['mul']:5.1f} {d['div']:4.0f} {d['sqrt']:4.0f} {d['pow']:3.0f} "
                    f"{d['flops']:6.1f} {d['gathered_bytes']:6.1f} {d['compulsory_bytes']:6.1f}   {thr:>3s} "
                    f"{d['pairs_per_s']:8.2e} {d['flops_per_s'] / 1e9:6.2f} "
                    f"{100 * f.get('of_vector_fma_peak', float('nan')):6.1f} "
                    f"{100 * f.get('of_scalar_muladd_peak', float('nan')):6.1f} "
                    f"{d['compulsory_Bps'] / 1e9:8.2f} {100 * f.get('of_dram_bw (compulsory bytes)', float('nan')):6.1f}")
            s = tr["stage_s"]
            stages = ", ".join(f"{k} {1e3 * v:.2f}" for k, v in s.items() if k not in ("step",))
            lines.append(f"  [{thr} thr] step {1e3 * tr['step_s']:.2f} ms: {stages} (ms)")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", nargs="+", default=DEFAULT_CASES, choices=list(CASES))
    p.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    p.add_argument("--steps", type=int, default=4, help="timed steps per repeat (default 4)")
    p.add_argument("--repeats", type=int, default=3, help="interleaved repeats (default 3)")
    p.add_argument("--no-peak", action="store_true", help="skip the machine peak measurement")
    p.add_argument("--peak-only", action="store_true", help="measure the peak only (no cases)")
    p.add_argument("--peak-from", metavar="JSON", nargs="+",
                   help="take the peak from an earlier roofline JSON (one measured on a quiet machine: "
                        "a peak measured under load is not the machine's); several: the per-metric maximum; "
                        "with --replot, recompute the fractions with it and rewrite the replotted JSON")
    p.add_argument("--out", default=None, help="JSON path (default benchmarks/results/roofline_<date>_<commit>.json)")
    p.add_argument("--no-plot", action="store_true")
    p.add_argument("--replot", metavar="JSON")
    a = p.parse_args(argv)
    if a.replot:
        res = json.loads(Path(a.replot).read_text())
        if a.peak_from:
            res["peak"], res["peak_source"] = merged_peak(a.peak_from)
            attach_fractions(res, res["peak"])
            Path(a.replot).write_text(json.dumps(res, indent=1))
        plot(res, Path(a.replot).with_suffix(".png"))
        print(table(res))
        return 0
    stamp = dt.date.today().strftime("%Y%m%d")
    res = {"date": stamp, "commit": commit(), "argv": sys.argv[1:], "loadavg_before": loadavg(),
           "numba": nb.__version__, "cases": []}
    if a.peak_from:
        res["peak"], res["peak_source"] = merged_peak(a.peak_from)
    else:
        res["peak"] = None if a.no_peak else peak(a.threads)
    if a.peak_only:
        a.cases, a.no_plot = [], True
    if res["peak"]:
        for thr, m in res["peak"]["threads"].items():
            print(f"peak {thr} thr: vector FMA {m['vector_fma_flops'] / 1e9:.1f} GF/s, scalar mul+add "
                  f"{m['scalar_muladd_flops'] / 1e9:.1f} GF/s, DRAM triad {m['dram_triad_Bps'] / 1e9:.1f} GB/s "
                  f"(copy {m['dram_copy_Bps'] / 1e9:.1f}), cache triad {m['cache_triad_Bps'] / 1e9:.1f} GB/s",
                  flush=True)
    for name in a.cases:
        t0 = time.perf_counter()
        try:
            res["cases"].append(time_case(name, a.threads, a.steps, a.repeats))
        except Exception as e:  # a case that cannot be built here (missing particle file) is reported
            res["cases"].append({"case": name, "error": f"{type(e).__name__}: {e}"})
        print(f"{name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    attach_fractions(res, res["peak"])
    res["loadavg_after"] = loadavg()
    kind = "peak" if a.peak_only else "roofline"
    out = Path(a.out) if a.out else HERE / "results" / f"{kind}_{stamp}_{res['commit']}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1))
    if not a.no_plot:
        plot(res, out.with_suffix(".png"))
    print(table(res))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
