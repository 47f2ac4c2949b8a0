"""`airblast estimate`: particles, time steps (eq 9), memory and core-hours of a scene
before running it, to compare with the paper's 68 M particles, 440,000 steps and
391,000 CPU hours (Chaussonnet et al. 2020, section 5).

Particles: counted in a lattice file when one is given; else the fluid volume of the
parametric nozzle (Pappus on its (r, z) profile, pipeline.geometry.cad) plus a wall
shell of thickness R on the wall patches and buffers of depth R behind the permeable
ones (surface area x R), over dx^3.
Steps: t_end / dt with dt the minimum of eq 9's criteria at the fastest expected
speed: the inlets' exit bulk velocity (mass balance through the contraction) with its
swirl, |u| = U_exit sqrt(1 + S_w^2).
Cost: pairs per step = neighbours (the kernel support's volume over dx^d) x passes,
at the pair rate per core measured by the benchmarks (PAIRS_PER_CORE_S).
"""

from __future__ import annotations

import math

import numpy as np

from solver.kernels import get_kernel

#: pair evaluations per second per core, 3D, measured (benchmarks/results,
#: speed_vs_error and taylor_green_vs_pysph: 2.1e7 (delta+-SPH) - 3.0e7 (summation) on
#: one core of the 2-core development machine)
PAIRS_PER_CORE_S = 2.5e7
#: resident bytes per particle: the core fields (id 8, x v 48, rho p m vol 32, phase
#: kind 2), permeable/wall extras and accelerations (~100), the neighbour list as
#: int32 at 1.3 x the mean count, and the post-processing-free solver temporaries (~150)
FIELD_BYTES = 8 + 48 + 32 + 2 + 100 + 150


def _profile_surfaces(scene) -> tuple[float, dict[str, float]]:
    from .geometry.cad import nozzle_profile, polygon_area_volume
    prof = nozzle_profile(scene.geometry.nozzle)
    _, vol = polygon_area_volume(prof.polygon())
    area: dict[str, float] = {}
    for e in prof.edges:
        if e.patch is None:
            continue
        p = e.pts
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        r_mid = 0.5 * (p[1:, 0] + p[:-1, 0])
        area[e.patch] = area.get(e.patch, 0.0) + float((2 * math.pi * r_mid * seg).sum())
    return vol, area


def count_particles(scene, particles: str | None = None) -> dict:
    if particles is not None:
        import h5py
        with h5py.File(particles, "r") as h5:
            kind = h5["kind"][...]
        return {"source": str(particles), "fluid": int((kind == 0).sum()), "wall": int((kind == 1).sum()),
                "buffer": int((kind == 2).sum()), "marker": int((kind == 3).sum()), "total": int(kind.size)}
    if scene.geometry is None or scene.geometry.source != "nozzle":
        raise ValueError("estimate without --particles needs the parametric nozzle (geometry.source: nozzle)")
    from .geometry.schema import NOZZLE_PATCHES
    R = scene.geometry.wall_layers * scene.h
    vol, area = _profile_surfaces(scene)
    dx3 = scene.dx**3
    wall = sum(a for p, a in area.items() if NOZZLE_PATCHES[p].startswith("wall")) * R
    perm = sum(a for p, a in area.items() if not NOZZLE_PATCHES[p].startswith("wall"))
    out = {"source": "CAD volumes (Pappus) and surface area x R", "fluid": int(vol / dx3),
           "wall": int(wall / dx3), "buffer": int(perm * R / dx3), "marker": int(perm / scene.dx**2)}
    out["total"] = sum(out[k] for k in ("fluid", "wall", "buffer", "marker"))
    return out


def fastest_speed(scene) -> float:
    """Largest expected |u|: each inlet's bulk velocity carried to the nozzle exit by
    mass balance, with its swirl (eq 12: u_theta ~ S_w U_z)."""
    from .post.nondim import contraction
    u = 0.0
    ratio = {}
    if scene.geometry is not None:
        ratio = {f"inlet_{k}": f for k, f in contraction(scene.geometry.nozzle).items()}
    for b in scene.boundaries:
        if b.type == "inlet":
            U = b.velocity.U * ratio.get(b.name, 1.0)
            u = max(u, U * math.sqrt(1.0 + b.velocity.swirl**2))
    return u


def estimate(scene, particles: str | None = None, cores: int = 2000) -> dict:
    """The figures of the module docstring for a run of the scene on ``cores`` cores."""
    n = count_particles(scene, particles)
    h, t = scene.h, scene.time
    u = fastest_speed(scene)
    lim = {}
    lim["convection (C1)"] = min(t.C1 * h / (u + p.c) for p in scene.phases)
    visc = [t.C2 * h * h * p.rho0 / p.mu for p in scene.phases if p.mu > 0]
    if scene.physics.viscosity and visc:
        lim["viscosity (C2)"] = min(visc)
    st = [t.C3 * math.sqrt(p.rho0 * h**3 / (2 * math.pi * p.sigma)) for p in scene.phases if p.sigma > 0]
    if scene.physics.surface_tension and st:
        lim["surface tension (C3)"] = min(st)
    crit = min(lim, key=lim.get)
    dt = lim[crit]
    steps = int(math.ceil(t.t_end / dt))
    support = get_kernel(scene.kernel).support * h
    neigh = (4.0 / 3.0 * math.pi if scene.dim == 3 else math.pi) * support**scene.dim / scene.dx**scene.dim
    passes = 4 if scene.physics.surface_tension else 2
    active = n["fluid"] + n["wall"] + n["buffer"]
    pairs = active * neigh * passes * steps
    core_s = pairs / PAIRS_PER_CORE_S
    mem = n["total"] * (FIELD_BYTES + 1.3 * neigh * 4)
    return {"scene": scene.name, "dx": scene.dx, "particles": n, "u_max_expected": u, "dt": dt,
            "dt_limited_by": crit, "dt_criteria": lim, "t_end": t.t_end, "steps": steps,
            "neighbours_per_particle": neigh, "passes_per_step": passes, "pair_evaluations": pairs,
            "memory_bytes": mem, "memory_GiB": mem / 2**30, "core_hours": core_s / 3600,
            "wall_hours_on": {"cores": cores, "hours": core_s / 3600 / cores},
            "pairs_per_core_s": PAIRS_PER_CORE_S,
            "paper": {"particles": 68e6, "steps": 440_000, "mean_dt": 30e-9, "cpu_hours": 391_000,
                      "cores": 2000, "source": "Chaussonnet et al. 2020, section 5"}}
