"""`airblast report`: one self-contained HTML page (figures inlined) and a Markdown
page of a pipeline run directory ``results/<scene>/``: the scene, the cost estimate,
the non-dimensional numbers (eqs 13-16, Table 3), the preprocessing reports, the run's
speed and mass balance, droplet statistics (D10, SMD = D32, eq 17), the fragmentation
tree, spectra and FTLE summaries, every figure, the validation speed-vs-error table
when validation results sit beside the run, and the time of every stage (Snakemake
``benchmark:`` files)."""

from __future__ import annotations

import base64
import csv
import html
import json
from pathlib import Path

import h5py
import numpy as np
from scipy.signal import find_peaks

from solver.io import write_text_atomic

#: figure files of the stages, in pipeline order (relative to results/<scene>/)
FIGURES = ["geometry/geometry.png", "geometry/fluid.repaired.png", "offset/offset.png", "lattice/particles.png",
           "pack/packed.png", "settle/settled.png", "post/average.png", "post/droplets.png", "post/tree.png", "post/spray.png",
           "post/momentum.png", "post/spectra.png", "post/ftle.png"]
STAGES = ["geometry", "repair", "offset", "lattice", "pack", "settle", "solve", "average", "droplets", "tree",
          "spray", "momentum", "spectra", "ftle", "nondim"]


def _json(path: Path) -> dict | None:
    return json.loads(path.read_text()) if path.exists() else None


def droplet_statistics(path: Path) -> dict:
    """Liquid structures per snapshot (attached and detached, min / max), and the detached
    droplets over all snapshots: count, D10, D32 (SMD, eq 17), D_max, per snapshot."""
    d, per, structures = [], [], []
    with h5py.File(path, "r") as h5:
        for name in sorted(k for k in h5.keys() if k.startswith("snap_")):
            g = h5[name]
            det = g["detached"][...].astype(bool)
            d.append(g["diameter"][...][det])
            per.append(int(det.sum()))
            structures.append(int(det.size))
    d = np.concatenate(d) if d else np.zeros(0)
    out = {"snapshots": len(per), "min_structures": min(structures, default=0),
           "max_structures": max(structures, default=0), "detached_total": int(d.size),
           "per_snapshot_last": per[-1] if per else 0, "per_snapshot_max": max(per) if per else 0}
    if d.size:
        out.update(D10=float(d.mean()), D32=float((d**3).sum() / (d**2).sum()), D_max=float(d.max()),
                   D_min=float(d.min()))
    return out


def tree_statistics(path: Path) -> dict:
    with h5py.File(path, "r") as h5:
        kind = h5["events/kind"][...]
        return {"nodes": int(h5["nodes/step"].shape[0]), "edges": int(h5["edges/mother"].shape[0]),
                "breakups": int((kind == 0).sum()), "coalescences": int((kind == 1).sum())}


def ftle_statistics(path: Path) -> dict:
    with h5py.File(path, "r") as h5:
        lam = h5["ftle"][...]
    lam = lam[np.isfinite(lam)]
    return {"n": int(lam.size), "min": float(lam.min()), "max": float(lam.max()), "mean": float(lam.mean()),
            "std": float(lam.std())} if lam.size else {"n": 0}


def probe_record_length(rundir: Path) -> float:
    with h5py.File(Path(rundir) / "probes.h5", "r") as h5:
        t = h5["time"][...]
    return float(t[-1] - t[0])


def spectra_statistics(path: Path) -> dict:
    """Per probe spectrum (``probes/csd_i_j``: |CSD| over f): the largest level above
    0 Hz and its frequency, and the strongest interior peak: a maximum at f >= 2 / T
    (two periods in the probe record of length T, from the run directory beside
    ``post/``) whose prominence is at least half its level, or None."""
    out = {}
    T = probe_record_length(Path(path).parent.parent / "run")
    with h5py.File(path, "r") as h5:
        def visit(name, obj):
            if isinstance(obj, h5py.Group) and "f" in obj and "abs" in obj:
                f, s = obj["f"][...], obj["abs"][...]
                if s.ndim != 1 or s.size < 3:
                    return
                k = int(np.argmax(s[1:])) + 1
                row = {"f_peak": float(f[k]), "peak": float(s[k]), "interior_peak_f": None}
                i0 = int(np.searchsorted(f, 2.0 / T))
                pk, props = find_peaks(s[i0:], prominence=0.0)
                real = pk[props["prominences"] >= 0.5 * s[i0:][pk]]  # stands out by half its level
                if real.size:
                    row["interior_peak_f"] = float(f[i0 + real[np.argmax(s[i0:][real])]])
                out[name] = row
        h5.visititems(visit)
    return out


def stage_times(root: Path) -> dict:
    """Wall seconds and peak memory per stage from Snakemake's benchmark files."""
    out = {}
    for st in STAGES:
        p = root / "benchmarks" / f"{st}.tsv"
        if p.exists():
            with open(p) as fh:
                row = next(csv.DictReader(fh, delimiter="\t"))
            out[st] = {"s": float(row["s"]), "max_rss_MB": float(row.get("max_rss") or "nan")}
    return out


def validation_table(root: Path) -> list[dict]:
    rows = []
    for p in sorted(root.parent.glob("*/result.json")):
        r = json.loads(p.read_text())
        rows.append({k: r.get(k) for k in ("case", "dim", "resolution", "n_particles", "n_steps", "wall_s",
                                           "particle_steps_per_s", "passed")})
    return rows


def collect(root: Path, scene_path: Path) -> dict:
    root = Path(root)
    rep = {"scene_name": root.name, "scene_yaml": Path(scene_path).read_text(),
           "estimate": _json(root / "estimate.json"), "nondim": _json(root / "post/nondim.json"),
           "geometry": _json(root / "geometry/geometry.json"),
           "repair": _json(root / "geometry/fluid.repaired.repair.json"),
           "offset": _json(root / "offset/offset.json"), "lattice": _json(root / "lattice/particles.json"),
           "pack": _json(root / "pack/packed.json"), "settle": _json(root / "settle/settled.json"),
           "solve": _json(root / "run/solve.json"),
           "times": stage_times(root), "validation": validation_table(root),
           "figures": [f for f in FIGURES if (root / f).exists()]}
    for name, fn in (("droplets", droplet_statistics), ("tree", tree_statistics), ("ftle", ftle_statistics),
                     ("spectra", spectra_statistics)):
        p = root / "post" / f"{name}.h5"
        rep[name] = fn(p) if p.exists() else None
    return rep


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k} {_fmt(x)}" for k, x in v.items())
    return str(v)


def _tables(rep: dict) -> list[tuple[str, list[tuple[str, str]]]]:
    """(section title, [(key, value)]) of the figures the page reports."""
    t = []
    e = rep["estimate"]
    if e:
        t.append(("Cost estimate (airblast estimate)", [
            ("particles", _fmt(e["particles"]["total"])), ("dt (eq 9)", f"{e['dt']:.3g} s, {e['dt_limited_by']}"),
            ("steps", _fmt(e["steps"])), ("memory", f"{e['memory_GiB']:.2f} GiB"),
            ("core-hours", f"{e['core_hours']:.3g}"),
            ("paper (68 M particles, 440,000 steps, 391,000 CPU h)", "for comparison")]))
    nd = rep["nondim"]
    if nd:
        keys = ("Re_l", "Re_g", "We_l", "We_g", "Oh", "M_phi", "GLR", "M_F")
        t.append(("Non-dimensional numbers (eqs 13-16)", [(k, _fmt(nd[k])) for k in keys if k in nd]))
    pre = []
    if rep["geometry"]:
        pre.append(("fluid volume (STL)", f"{rep['geometry']['volume_stl']:.4g} m^3"))
    if rep["repair"]:
        pre.append(("repair", _fmt({k: rep["repair"].get(k) for k in ("merged_vertices", "flipped_faces",
                                                                       "holes_filled", "watertight")})))
    if rep["offset"]:
        pre.append(("wall shell", _fmt({k: v for k, v in rep["offset"].items()
                                        if k in ("R", "thickness_wall_min", "thickness_permeable_max", "passed")})))
    if rep["lattice"]:
        pre.append(("lattice", _fmt(rep["lattice"]["counts"])))
        pre.append(("lattice volume error", f"{rep['lattice']['volume_rel_error']:+.2e}"))
    if rep["pack"]:
        pre.append(("packing", f"{rep['pack']['iterations']} iterations, converged {rep['pack']['converged']}"))
        pre.append(("packing before", _fmt(rep["pack"]["before"])))
        pre.append(("packing after", _fmt(rep["pack"]["after"])))
        if rep["pack"].get("sides"):
            pre.append(("packing: sides of the surface layer (dithered)", _fmt(rep["pack"]["sides"])))
    st = rep.get("settle")
    if st and st["steps"]:
        last = st["history"][-1]
        pre.append(("settling", f"{st['steps']} damped steps (velocity x {st['factor']} each), fluid moved "
                                f"{st['displacement_dx']['max']:.3f} dx at most"))
        pre.append(("settling: first / last |a| RMS h / c^2",
                    ", ".join(f"{n} {st['history'][0][n]['a_rms_h_over_c2']:.2e} / {s_['a_rms_h_over_c2']:.2e}"
                              for n, s_ in last.items() if n != "step")))
    if pre:
        t.append(("Preprocessing", pre))
    s = rep["solve"]
    if s:
        t.append(("Solve", [("particles", _fmt(s["n_particles"])), ("steps", _fmt(s["n_steps"])),
                            ("physical time", f"{s['t_end']:.4g} s"), ("wall time", f"{s['wall_s']:.1f} s"),
                            ("particle-steps/s", f"{s['particle_steps_per_s']:.3g}"),
                            ("pair evaluations/s", f"{s['pairs_per_s']:.3g}"),
                            ("fluid mass start / end", f"{_fmt(s['fluid_mass_start'])} / {_fmt(s['fluid_mass_end'])} kg"),
                            ("mass through patches", _fmt(s["boundary_mass"])),
                            ("mass balance (relative)", f"{s['mass_imbalance_rel']:.2e}")]))
    for name, title in (("droplets", "Droplets (CCL, detached)"), ("tree", "Fragmentation tree"),
                        ("ftle", "FTLE field [1/s]")):
        if rep[name]:
            t.append((title, [(k, _fmt(v)) for k, v in rep[name].items()]))
    if rep["spectra"]:
        t.append(("Spectra (peaks)", [(k, _fmt(v)) for k, v in rep["spectra"].items()]))
    if rep["times"]:
        t.append(("Stage times (Snakemake benchmark)", [(k, f"{v['s']:.1f} s, {v['max_rss_MB']:.0f} MB")
                                                        for k, v in rep["times"].items()]))
    return t


def render_markdown(rep: dict) -> str:
    out = [f"# airblast run: {rep['scene_name']}", ""]
    for title, rows in _tables(rep):
        out += [f"## {title}", "", "| | |", "|---|---|"] + [f"| {k} | {v} |" for k, v in rows] + [""]
    if rep["validation"]:
        cols = list(rep["validation"][0])
        out += ["## Validation (speed against error)", "", "| " + " | ".join(cols) + " |",
                "|" + "---|" * len(cols)]
        out += ["| " + " | ".join(_fmt(r[c]) for c in cols) + " |" for r in rep["validation"]] + [""]
    out += ["## Figures", ""] + [f"![{f}](../{f})" for f in rep["figures"]] + [""]
    out += ["## Scene", "", "```yaml", rep["scene_yaml"].rstrip(), "```", ""]
    return "\n".join(out)


def render_html(rep: dict, root: Path) -> str:
    esc = html.escape
    body = [f"<h1>airblast run: {esc(rep['scene_name'])}</h1>"]
    for title, rows in _tables(rep):
        body.append(f"<h2>{esc(title)}</h2><table>" +
                    "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in rows) + "</table>")
    if rep["validation"]:
        cols = list(rep["validation"][0])
        body.append("<h2>Validation (speed against error)</h2><table><tr>" +
                    "".join(f"<th>{esc(c)}</th>" for c in cols) + "</tr>" +
                    "".join("<tr>" + "".join(f"<td>{esc(_fmt(r[c]))}</td>" for c in cols) + "</tr>"
                            for r in rep["validation"]) + "</table>")
    body.append("<h2>Figures</h2>")
    for f in rep["figures"]:
        data = base64.b64encode((root / f).read_bytes()).decode()
        body.append(f"<figure><img src='data:image/png;base64,{data}' style='max-width:100%'>"
                    f"<figcaption>{esc(f)}</figcaption></figure>")
    body.append(f"<h2>Scene</h2><pre>{esc(rep['scene_yaml'])}</pre>")
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
             "th,td{border:1px solid #ccc;padding:3px 8px;text-align:left}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>airblast {esc(rep['scene_name'])}</title>"
            f"<style>{style}</style></head><body>{''.join(body)}</body></html>\n")


def write_report(root, scene_path, out_dir) -> dict:
    root, out = Path(root), Path(out_dir)
    rep = collect(root, Path(scene_path))
    write_text_atomic(out / "report.md", render_markdown(rep))
    write_text_atomic(out / "report.html", render_html(rep, root))
    return rep
