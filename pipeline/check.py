"""`airblast check RESULTS_DIR`: content checks of a finished pipeline run (what CI runs
after the tiny-nozzle DAG): every stage's output must hold what it promises, not only
exist. Each check returns (passed, detail)."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import yaml

from .report import droplet_statistics, ftle_statistics, spectra_statistics, tree_statistics


def _load(root: Path, rel: str) -> dict:
    return json.loads((root / rel).read_text())


def _finite_nonzero(path: Path) -> tuple[bool, str]:
    vals = []
    with h5py.File(path, "r") as h5:
        h5.visititems(lambda n, o: vals.append(o[...].ravel()) if isinstance(o, h5py.Dataset)
                      and o.dtype.kind == "f" and o.size else None)
    if not vals:
        return False, "no float datasets"
    v = np.concatenate(vals)
    fin = v[np.isfinite(v)]
    return bool(fin.size and np.any(fin != 0)), f"{v.size} values, {fin.size} finite, max |v| {np.abs(fin).max() if fin.size else 0:.3g}"


def checks(root) -> dict[str, tuple[bool, str]]:
    root = Path(root)
    out: dict[str, tuple[bool, str]] = {}

    def run(name, fn):
        try:
            out[name] = fn()
        except (OSError, KeyError, ValueError) as e:  # a missing or malformed output fails its check
            out[name] = (False, f"{type(e).__name__}: {e}")

    def geometry():
        g = _load(root, "geometry/geometry.json")
        n = len(g.get("patches", {}))
        return g["volume_stl"] > 0 and n >= 2, f"volume {g['volume_stl']:.4g} m^3, {n} patches"

    def repair():
        r = _load(root, "geometry/fluid.repaired.repair.json")
        return bool(r["watertight"]), f"watertight {r['watertight']}, volume {r.get('volume', float('nan')):.4g}"

    def offset():
        o = _load(root, "offset/offset.json")
        return bool(o["passed"]), (f"wall thickness >= {o['thickness_wall_min']:.3g} m (R = {o['R']:.3g} m), "
                                   f"permeable {o['thickness_permeable_max']:.3g} m")

    def lattice():
        lt = _load(root, "lattice/particles.json")
        c, err = lt["counts"], lt["volume_rel_error"]
        ok = c["fluid"] > 0 and c["wall"] > 0 and c["buffer"] > 0 and c["marker"] > 0 and abs(err) < 0.02
        return ok, f"{c}, volume error {err:+.2e} (< 2 %)"

    def pack():
        p = _load(root, "pack/packed.json")
        esc = p["after"]["escaped"]
        return esc["fluid"] == 0 and esc["wall"] == 0, f"escaped {esc}, {p['iterations']} iterations"

    def settle():
        st = _load(root, "settle/settled.json")
        if not st["steps"]:
            return True, "no settling (geometry.settle_steps: 0), the packed start as it is"
        first, last = st["history"][0], st["history"][-1]
        fell = {n: last[n]["a_rms_h_over_c2"] / first[n]["a_rms_h_over_c2"] for n in last if n != "step"}
        ok = all(r < 1.0 for r in fell.values())
        return ok, (f"{st['steps']} damped steps; |a| RMS last / first "
                    f"{', '.join(f'{n} {r:.3g}' for n, r in fell.items())} (< 1), "
                    f"{st['changed_kind']} fluid particles into an outlet buffer")

    def solve():
        s = _load(root, "run/solve.json")
        t_end = yaml.safe_load((root / "run/scene.yaml").read_text())["time"]["t_end"]
        rel = s["mass_imbalance_rel"]
        ex = s.get("excluded_mass_rel", 0.0)  # fluid that went through a wall
        ok = s["n_steps"] > 0 and s["t_end"] >= t_end * (1 - 1e-9) and abs(rel) < 1e-9 and ex < 1e-3
        return ok, (f"{s['n_steps']} steps to t = {s['t_end']:.3g} s of {t_end:.3g} s, "
                    f"mass balance {rel:.1e} (< 1e-9), excluded through walls: "
                    f"{s.get('excluded_particles', 0)} particles, {ex:.1e} of the mass (< 1e-3)")

    def droplets():
        # the CCL finds the liquid in every snapshot, and the sheet has shed detached
        # droplets (the tiny run: several in flight from ~136 us on, see its scene)
        d = droplet_statistics(root / "post/droplets.h5")
        ok = d["snapshots"] > 0 and d["min_structures"] >= 1 and d["per_snapshot_max"] >= 2
        return ok, json.dumps(d)

    def tree():
        t = tree_statistics(root / "post/tree.h5")
        return t["nodes"] > 0, json.dumps(t)

    def spectra():
        # every probe pair's spectrum finite with energy, and at least one with an interior
        # peak (at two or more periods per record, prominent by half its level)
        s = spectra_statistics(root / "post/spectra.h5")
        ok = bool(s) and all(np.isfinite(v["peak"]) and v["peak"] > 0 for v in s.values())
        inner = {k[7:]: round(v["interior_peak_f"]) for k, v in s.items() if v["interior_peak_f"] is not None}
        return ok and bool(inner), f"{len(s)} probe spectra with energy; interior peaks [Hz]: {inner}"

    def ftle():
        f = ftle_statistics(root / "post/ftle.h5")
        return f["n"] > 0 and f["std"] > 0, json.dumps(f)

    def report():
        html = (root / "report/report.html").read_text()
        n = html.count("<img")
        return n >= 8, f"{n} figures"

    for name, fn in (("geometry", geometry), ("repair", repair), ("offset", offset), ("lattice", lattice),
                     ("pack", pack), ("settle", settle), ("solve", solve), ("droplets", droplets), ("tree", tree),
                     ("spectra", spectra), ("ftle", ftle), ("report", report)):
        run(name, fn)
    for name in ("average", "spray", "momentum"):
        run(name, lambda name=name: _finite_nonzero(root / f"post/{name}.h5"))
    return out
