"""Is a lattice an attractor of the solver's quiescent dynamics? (docs/packing.md,
"Why the settling keeps a drift")

A periodic box of the tiny nozzle's gas (paper_gas: rho0 = 13.2, c = 340, gamma = 1;
summation density, eq 5a pressure force, Cleary viscosity; quintic, h = dx), filled with
a cubic, face-centred (fcc) or body-centred (bcc) lattice of volume dx^3 per particle,
each particle moved by up to ``jitter`` dx (uniform, seeded), then run with the fluid's
velocity damped by ``factor`` after each step, as `airblast settle` does. Logged every
``every`` steps: max / RMS of |a| h / c^2 and |u| / c, the displacement from the lattice
(max / RMS, in dx, the mean shift removed) and the energy

    E = sum_a m_a e(rho_a) + 1/2 m_a |v_a|^2,  de/drho = p / rho^2 (eq 7),

relative to the perfect lattice's, per particle, in units of m c^2. The pressure force
of eq 5a differs from the gradient of sum m e(rho) only at second order in the density
deviations, so under damping E must fall; if it falls below the lattice's, the lattice
was not a minimum (a saddle) and the particles leave it however small the disturbance.

``--free N`` then zeroes the velocity and runs N undamped steps: the quiescent restart of
validation-data 3.5 (max / RMS |u| / c after 100 steps < 1e-3 c) from where the damping
stopped.

    python benchmarks/lattice_stability.py --out benchmarks/results/lattice_stability_DATE.json
    python benchmarks/lattice_stability.py --lattices cubic fcc --p-back 3e5 --jitter 0.1 \
        --steps 1000 --free 100 --out ..._free_jitter0.1.json
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

#: conventional cell of each lattice, in units of its side a, and a for dx^3 per particle
CELLS = {"cubic": (np.zeros((1, 3)), 1.0),
         "fcc": (np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]), 4.0 ** (1 / 3)),
         "bcc": (np.array([[0, 0, 0], [0.5, 0.5, 0.5]]), 2.0 ** (1 / 3))}
DX = 1.0e-4


def lattice(name: str, cells: int) -> tuple[np.ndarray, float]:
    """Positions of ``cells``^3 conventional cells of lattice ``name`` and the box side."""
    base, a = CELLS[name]
    g = np.stack(np.meshgrid(*[np.arange(cells)] * 3, indexing="ij"), -1).reshape(-1, 1, 3)
    return ((g + base[None] + 0.25) * a * DX).reshape(-1, 3), cells * a * DX


def energy(ps, ph) -> float:
    """sum m e(rho) + 1/2 m v^2 (e: solver.terms.eos.internal_energy)."""
    from solver.terms.eos import internal_energy
    e = internal_energy(ps.rho, ph.rho0, ph.c, ph.gamma, ph.p_back)
    return float((ps.m * e).sum() + 0.5 * (ps.m * (ps.v**2).sum(1)).sum())


def one(name: str, p_back: float, *, cells: int, jitter: float, factor: float, steps: int,
        every: int, seed: int, free: int = 0) -> dict:
    from pipeline.scene import parse_scene
    from pipeline.solve import solver_config
    from solver.integrator import PredictorCorrector
    from solver.parallel.domain import Domain
    from solver.particles import ParticleSet
    from solver.run import _sort
    x_lat, L = lattice(name, cells)
    scene = parse_scene({"name": f"lattice-{name}", "dim": 3, "dx": DX, "h_over_dx": 1.0,
                         "domain": {"lo": [0.0] * 3, "hi": [L] * 3, "periodic": [True] * 3},
                         "phases": [{"name": "gas", "preset": "paper_gas", "p_back": p_back}],
                         "physics": {"viscosity": True, "density": "summation"},
                         "time": {"t_end": 1.0, "output_interval": 0.5}})
    cfg = solver_config(scene)
    ph = scene.phases[0]
    ps = ParticleSet.create(x_lat, 1.0, rho=ph.rho0)
    scheme = Domain(cfg).make_scheme()
    # masses that make the perfect lattice's summation density rho0 (as pipeline.solve's box)
    scheme.summation_density(ps, scheme.neighbours(ps))
    ps.m[:] = ph.rho0 / ps.rho.mean()
    scheme.summation_density(ps, scheme.neighbours(ps))
    unit = ps.n * ps.m[0] * ph.c**2
    e_lat = energy(ps, ph)
    rng = np.random.default_rng(seed)
    ps.x += rng.uniform(-jitter, jitter, ps.x.shape) * DX
    integ = PredictorCorrector(scheme)
    _sort(ps, scheme)
    t0 = time.perf_counter()
    ev = integ.start(ps)
    dt, _ = scheme.dt(ev)
    hist = []

    def log(k):
        o = np.argsort(ps.id)
        d = ps.x[o] - x_lat
        d -= np.round(d / L) * L
        d = np.linalg.norm(d - d.mean(axis=0), axis=1) / DX
        a = np.linalg.norm(ps.extra["a"], axis=1) * cfg.h / ph.c**2
        u = np.linalg.norm(ps.v, axis=1) / ph.c
        hist.append({"step": k, "a_max": float(a.max()), "a_rms": float(np.sqrt((a**2).mean())),
                     "u_max": float(u.max()), "u_rms": float(np.sqrt((u**2).mean())),
                     "disp_max": float(d.max()), "disp_rms": float(np.sqrt((d**2).mean())),
                     "energy": (energy(ps, ph) - e_lat) / unit})
    log(0)
    for k in range(1, steps + 1):
        if k % cfg.sort_every == 0:
            _sort(ps, scheme)
        ev = integ.step(ps, dt)
        if k % every == 0:
            log(k)
        ps.v *= factor
        dt, _ = scheme.dt(ev)
    out = {}
    if free:  # the quiescent restart of validation-data 3.5 from where the damping stopped
        ps.v[:] = 0.0
        ev = integ.start(ps)
        dt, _ = scheme.dt(ev)
        for k in range(free):
            ev = integ.step(ps, dt)
            dt, _ = scheme.dt(ev)
        u = np.linalg.norm(ps.v, axis=1) / ph.c
        out["free"] = {"steps": free, "u_max": float(u.max()), "u_rms": float(np.sqrt((u**2).mean()))}
    return {**out, "lattice": name, "p_back": p_back, "p_back_over_rho_c2": p_back / (ph.rho0 * ph.c**2),
            "n_particles": int(ps.n), "dt_c_over_h": dt * ph.c / cfg.h, "wall_s": time.perf_counter() - t0,
            "history": hist}


def plot(res: dict, png: Path) -> None:
    from pipeline.post.common import new_figure, savefig_atomic
    fig, ax = new_figure(1, 3, figsize=(18, 4.6))
    ratios = sorted({r["p_back_over_rho_c2"] for r in res["runs"]})
    colour = {q: f"C{i % 10}" for i, q in enumerate(ratios)}
    style = {"cubic": "-", "fcc": "--", "bcc": ":"}
    for r in res["runs"]:
        s = [h["step"] for h in r["history"]]
        lab = f"{r['lattice']}, p_back = {r['p_back_over_rho_c2']:.2g} rho c^2"
        for a_, key in zip(ax[:2], ("disp_max", "a_max")):
            a_.semilogy(s, [max(h[key], 1e-12) for h in r["history"]], style[r["lattice"]],
                        color=colour[r["p_back_over_rho_c2"]], label=lab, lw=1)
    for name in style:
        rr = sorted((r for r in res["runs"] if r["lattice"] == name), key=lambda r: r["p_back"])
        if rr:
            ax[2].semilogy([r["p_back_over_rho_c2"] for r in rr], [r["history"][-1]["disp_max"] for r in rr],
                           style[name] + "o", color="k", label=name)
    ax[2].axhline(res["jitter"] * 3**0.5, color="grey", lw=0.8)
    ax[2].text(0.0, res["jitter"] * 3**0.5 * 1.15, "start (jitter)", fontsize=7, color="grey")
    for a_, t in zip(ax[:2], ("displacement from the lattice, max [dx]", "|a| h / c^2, max")):
        a_.set_xlabel("damped step")
        a_.set_title(t)
    ax[2].set_xscale("symlog", linthresh=0.01)
    ax[2].set_xlim(left=0.0)
    ax[2].set_xlabel("p_back / (rho0 c^2)")
    ax[2].set_title(f"displacement max after {res['steps']} steps [dx]")
    for a_ in ax:
        a_.grid(True, which="both", alpha=0.3)
    ax[2].legend(fontsize=8)
    fig.legend(*ax[0].get_legend_handles_labels(), loc="center right", fontsize=6)
    fig.suptitle(f"periodic gas lattice, jitter {res['jitter']} dx, u <- {res['factor']} u each step")
    fig.tight_layout(rect=(0, 0, 0.88, 1))
    savefig_atomic(fig, png)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--lattices", nargs="+", default=["cubic", "fcc", "bcc"], choices=sorted(CELLS))
    p.add_argument("--p-back", nargs="+", type=float, default=[0.0, 3.0e4, 1.0e5, 2.0e5, 3.0e5, 6.0e5, 1.0e6, 3.0e6])
    p.add_argument("--cells", type=int, default=0, help="conventional cells per side (default: about 16 dx)")
    p.add_argument("--jitter", type=float, default=0.01, help="largest move of a particle per axis [dx]")
    p.add_argument("--factor", type=float, default=0.99)
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--every", type=int, default=50)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--free", type=int, default=0,
                   help="then this many undamped steps from rest (max / RMS |u| / c logged)")
    p.add_argument("--out", default="lattice_stability.json")
    a = p.parse_args()
    runs = []
    for name in a.lattices:
        cells = a.cells or max(1, round(16 / CELLS[name][1]))
        for pb in a.p_back:
            r = one(name, pb, cells=cells, jitter=a.jitter, factor=a.factor, steps=a.steps,
                    every=a.every, seed=a.seed, free=a.free)
            last = r["history"][-1]
            print(f"{name:5s} p_back {pb:.1e}: disp max {last['disp_max']:.3f} dx, |a| max "
                  f"{last['a_max']:.2e}, |u| max {last['u_max']:.2e} c, E - E_lattice "
                  f"{last['energy']:+.2e} m c^2 ({r['wall_s']:.0f} s)"
                  + (f"; {a.free} free steps: |u| max {r['free']['u_max']:.2e} c" if a.free else ""), flush=True)
            runs.append(r)
    from solver.io import write_json_atomic
    res = {"jitter": a.jitter, "factor": a.factor, "steps": a.steps, "seed": a.seed, "free": a.free, "runs": runs}
    write_json_atomic(a.out, res)
    plot(res, Path(a.out).with_suffix(".png"))


if __name__ == "__main__":
    main()
