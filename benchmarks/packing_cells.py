"""The packing's cell list per iteration (issue 5): built fresh (``SortedCells.build``)
against sorted anew in place (``SortedCells.refresh``, what ``pack`` does), each followed
by the iteration's gradient sums over the movers, on the paper geometry's packing
support at a given dx. The two run in alternating blocks in one process, so that they
see the same machine state. Writes JSON.

    python benchmarks/packing_cells.py --dx 1e-4 5e-5 --repeats 4 --out packing_cells.json

Each dx runs in its own process.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def one(dx: float, repeats: int, members: bool) -> dict:
    from pipeline.geometry.packing import _gradient_sums, _Problem
    from preprocess_scale import paper_lattice
    from solver.kernels import get_kernel
    from solver.neighbours import SortedCells
    out = {"dx": dx, "members": "dithered" if members else "distance"}
    with tempfile.TemporaryDirectory() as d:
        mesh, _, res = paper_lattice(dx, Path(d), out)
    kern = get_kernel("quintic")
    prob = _Problem(res.particles, mesh, dx, dx, 3 * dx, 4 * dx, kern, members=members)
    del res
    x = prob.x0.copy()
    prob.apply_dither(x)
    xi = x[:prob.n_iter]
    mov = np.flatnonzero(prob.movable)
    out.update(n_rows=len(mov), n_cells_list=len(xi))
    radius = kern.support * dx
    kept = SortedCells.build(xi, radius)
    sums = (np.empty(len(mov)), np.empty((len(mov), 3)))
    times = {"build": {"cells": [], "sums": []}, "refresh": {"cells": [], "sums": []}}
    for block in range(2 * repeats + 1):
        mode = "refresh" if block % 2 else "build"
        for _ in range(3):
            t0 = time.perf_counter()
            if mode == "build":
                cells, o = SortedCells.build(xi, radius), None
            else:
                kept.refresh(xi)
                cells, o = kept, sums
            t1 = time.perf_counter()
            _gradient_sums(kern, xi, mov, dx, dx, cells=cells, out=o)
            t2 = time.perf_counter()
            if block:           # the first block compiles
                times[mode]["cells"].append(t1 - t0)
                times[mode]["sums"].append(t2 - t1)
    for mode, t in times.items():
        out[mode] = {k: {"median_s": float(np.median(v)), "min_s": float(np.min(v)), "max_s": float(np.max(v)),
                         "n": len(v)} for k, v in t.items()}
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dx", type=float, nargs="+", default=[1e-4])
    p.add_argument("--repeats", type=int, default=4, help="blocks of 3 iterations of each")
    p.add_argument("--members", choices=("distance", "dithered"), default="dithered")
    p.add_argument("--out", default="packing_cells.json")
    p.add_argument("--one", type=float, default=None, help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.one is not None:
        print(json.dumps(one(a.one, a.repeats, a.members == "dithered"), default=float))
        return
    runs = []
    for dx in a.dx:
        res = subprocess.run([sys.executable, __file__, "--one", str(dx), "--repeats", str(a.repeats),
                              "--members", a.members], capture_output=True, text=True, check=True)
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
        r = runs[-1]
        print(f"dx {dx:g}: {r['n_rows']} rows over {r['n_cells_list']}; cells build "
              f"{r['build']['cells']['median_s']:.3f} s, refresh {r['refresh']['cells']['median_s']:.3f} s; "
              f"sums after them {r['build']['sums']['median_s']:.3f} / {r['refresh']['sums']['median_s']:.3f} s",
              flush=True)
    from solver.io import write_json_atomic
    write_json_atomic(a.out, {"runs": runs, "loadavg_end": Path("/proc/loadavg").read_text().split()[:3]})


if __name__ == "__main__":
    main()
