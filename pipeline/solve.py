"""The solve stage: scene -> solver parameters and initial particles -> run directory."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from solver.config import PhaseTable, ShiftingParams, SolverConfig
from solver.io import read_snapshot, write_json_atomic
from solver.kernels import get_kernel
from solver.neighbours import Box
from solver.parallel.comm import world
from solver.particles import Kind, ParticleSet
from solver.run import RunStats, run

from .permeable import (inlet_velocity, lattice_to_solver, patch_configs, permeable_particles,
                        resolve_boundaries)
from .scene import Scene, SceneError, load_scene


def solver_config(scene: Scene, patches: list[dict] | None = None) -> SolverConfig:
    """``patches``: the patch table of a geometry particle file (its wall patches'
    roles give the per-group slip flags)."""
    sh = scene.physics.shifting
    t = scene.time
    return SolverConfig(
        dim=scene.dim, dx=scene.dx, h=scene.h,
        box=Box.make(scene.domain.lo, scene.domain.hi, scene.domain.periodic),
        phases=PhaseTable.from_rows([p.model_dump() for p in scene.phases],
                                    {tuple(q.phases): q.sigma for q in scene.physics.surface_tension_pairs}),
        t_end=t.t_end, output_interval=t.output_interval, kernel=scene.kernel,
        viscosity=scene.physics.viscosity, viscosity_model=scene.physics.viscosity_model, density=scene.physics.density, delta=scene.physics.delta,
        gravity=None if scene.physics.gravity is None else tuple(scene.physics.gravity),
        gravity_ramp=scene.physics.gravity_ramp,
        surface_tension=scene.physics.surface_tension,
        interface_pressure=scene.physics.interface_pressure,
        shifting=ShiftingParams(sh.A, sh.n, sh.max_displacement, sh.velocity_correction) if sh.enabled else None,
        C=(t.C1, t.C2, t.C3, t.C4), dt_fixed=t.dt_fixed, dt_collapse=t.dt_collapse,
        checkpoint_every=scene.output.checkpoint_every, keep_checkpoints=scene.output.keep_checkpoints,
        sort_every=scene.output.sort_every, output_fields=tuple(scene.output.fields),
        wall_slip=_wall_slip(scene, patches),
        permeable=patch_configs(scene),
        probes=tuple(tuple(pt) for pt in scene.output.probes), probe_every=scene.output.probe_every,
    )


def _wall_slip(scene: Scene, patches: list[dict] | None) -> tuple[bool, ...]:
    """Slip flag per wall ``group``: box sides then the pipe, or a geometry's patches
    (group = patch id; wall_slip patches slip, wall_noslip ones do not)."""
    if patches:
        slip = [False] * (max(p["group"] for p in patches) + 1)
        for p in patches:
            slip[p["group"]] = p["role"] == "wall_slip"
        return tuple(slip)
    return tuple(w.slip for w in scene.initial.walls) + \
        ((scene.initial.pipe.slip,) if scene.initial.pipe is not None else ())


def mass_function(scene: Scene):
    """m(phase, rho) of a lattice particle: rho dx^d (continuity), or rho over the
    lattice kernel sum so that eq 3 gives rho on the lattice (summation)."""
    dx, d = scene.dx, scene.dim
    if scene.physics.density == "continuity":
        return lambda iph, r: r * dx**d
    ksum = lattice_kernel_sum(d, scene.h, dx, scene.kernel)
    return lambda iph, r: r / ksum


def lattice_kernel_sum(dim: int, h: float, dx: float, kernel: str = "quintic") -> float:
    """sum_b W_ab at a point of an infinite cubic lattice (validation-data 0.1):
    1.000063 / dx^2 in 2D at h = dx, not exactly 1 / dx^d."""
    k = get_kernel(kernel)
    n = int(math.ceil(k.support * h / dx)) + 1
    g = np.arange(-n, n + 1) * dx
    pts = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)
    r = np.linalg.norm(pts, axis=1)
    norm = k.norm(dim, h)
    return float(sum(k.w(float(ri), h, norm) for ri in r))


def region_phases(scene: Scene, x: np.ndarray) -> np.ndarray:
    """Phase index of each point: ``initial.phase`` (default the first phase), then each
    of ``initial.regions`` in order over it (box, circle, band, sine interface)."""
    phase = np.full(len(x), scene.phase_index(scene.initial.phase), np.int8)
    for r, inside in zip(scene.initial.regions, region_masks(scene, x)):
        phase[inside] = scene.phase_index(r.phase)
    return phase


def region_masks(scene: Scene, x: np.ndarray) -> list[np.ndarray]:
    """Which points lie in each of ``initial.regions``."""
    lo = np.asarray(scene.domain.lo, float)
    out = []
    for r in scene.initial.regions:
        if r.shape == "box":
            inside = np.all((x > np.asarray(r.lo)) & (x < np.asarray(r.hi)), axis=1)
        elif r.shape == "circle":
            inside = ((x - np.asarray(r.centre)) ** 2).sum(1) < r.radius**2
        elif r.shape == "band":
            inside = (x[:, r.axis] > r.lo) & (x[:, r.axis] < r.hi)
        else:  # sine
            y = r.level + r.amplitude * np.sin(2 * np.pi * (x[:, r.along] - lo[r.along]) / r.wavelength)
            inside = x[:, r.axis] > y if r.side == "above" else x[:, r.axis] < y
        out.append(inside)
    return out


def _hydrostatic_columns(scene: Scene, x: np.ndarray, rho0: np.ndarray, fluid: np.ndarray,
                         g: np.ndarray) -> np.ndarray:
    """p - p_back of a layered fluid at rest under gravity along one axis: the weight
    sum_(above) rho0 |g| dx of the lattice column above each particle plus half its own
    cell, integrated from the fluid's top (p = 0 there). Wall particles get 0."""
    axis = int(np.flatnonzero(g)[0])
    dx = scene.dx
    up = -np.sign(g[axis])  # pressure grows against the direction of g
    col = np.delete(np.rint(x / dx).astype(np.int64), axis, axis=1)
    key = np.unique(col, axis=0, return_inverse=True)[1].ravel() if col.shape[1] else np.zeros(len(x), int)
    dp = np.zeros(len(x))
    w = np.where(fluid, rho0 * abs(g[axis]) * dx, 0.0)
    order = np.lexsort((-up * x[:, axis], key))
    ks, ws = key[order], w[order]
    cs = np.cumsum(ws)
    start = np.r_[0, np.flatnonzero(np.diff(ks)) + 1]
    base = np.repeat(cs[start] - ws[start], np.diff(np.r_[start, len(ks)]))
    dp[order] = cs - base - 0.5 * ws
    return np.where(fluid, dp, 0.0)


def _exact_pressure(scene: Scene, x: np.ndarray) -> np.ndarray | None:
    """The analytic pressure of the initial state (above p_back), or None where uniform:
    Taylor-Green's, or hydrostatic p = rho0 g . (x - x_s) below the fluid's top x_s."""
    prof = scene.initial.velocity
    if not prof.pressure:
        return None
    lo = np.asarray(scene.domain.lo)
    L = np.asarray(scene.domain.hi) - lo
    rho0 = scene.phases[scene.phase_index(scene.initial.phase)].rho0
    if scene.initial.regions and scene.physics.gravity is not None and any(scene.initial.walls):
        g = np.where(scene.domain.periodic, 0.0, np.asarray(scene.physics.gravity, float))
        if np.count_nonzero(g) == 1:  # layered phases: integrate the column weight
            rho0s = np.array([p.rho0 for p in scene.phases])[region_phases(scene, x)]
            return _hydrostatic_columns(scene, x, rho0s, _inside(scene, x), g)
    if prof.profile == "taylor_green":
        X, Y = 4 * np.pi * (x[:, 0] - lo[0]) / L[0], 4 * np.pi * (x[:, 1] - lo[1]) / L[1]
        return -0.25 * rho0 * prof.U**2 * (np.cos(X) + np.cos(Y))
    g = scene.physics.gravity
    if g is not None and any(scene.initial.walls):
        # no mean pressure gradient can stand along a periodic axis
        g = np.where(scene.domain.periodic, 0.0, np.asarray(g, float))
        fb = scene.initial.fluid_box or scene.domain
        top = np.where(g < 0, fb.hi, fb.lo)
        return rho0 * ((x - top) @ g)
    return None


def _initial_velocity(scene: Scene, x: np.ndarray) -> np.ndarray:
    prof = scene.initial.velocity
    lo = np.asarray(scene.domain.lo)
    L = np.asarray(scene.domain.hi) - lo
    v = np.zeros_like(x)
    if prof.profile == "taylor_green":
        if scene.dim != 2:
            raise SceneError("initial.velocity.profile 'taylor_green' is a 2D flow: set dim: 2")
        X, Y = 2 * np.pi * (x[:, 0] - lo[0]) / L[0], 2 * np.pi * (x[:, 1] - lo[1]) / L[1]
        v[:, 0] = -prof.U * np.cos(X) * np.sin(Y)
        v[:, 1] = prof.U * np.sin(X) * np.cos(Y)
    elif prof.profile == "shear_wave":
        z = 2 * np.pi * (x[:, -1] - lo[-1]) / L[-1]
        v[:, 0] = prof.U * np.sin(z)
    elif prof.profile == "oscillating_drop":
        if scene.dim != 2:
            raise SceneError("initial.velocity.profile 'oscillating_drop' is a 2D flow: set dim: 2")
        xc = x - (lo + 0.5 * L)
        r = np.maximum(np.sqrt((xc**2).sum(1)), 1e-12 * L.max())
        e = np.exp(-r / prof.r0)
        v[:, 0] = prof.U * xc[:, 0] / prof.r0 * (1 - xc[:, 1] ** 2 / (prof.r0 * r)) * e
        v[:, 1] = -prof.U * xc[:, 1] / prof.r0 * (1 - xc[:, 0] ** 2 / (prof.r0 * r)) * e
    elif prof.profile == "inlet":
        inlets = [b for b in scene.boundaries if b.type == "inlet"]
        if not inlets:
            raise SceneError("initial.velocity.profile 'inlet' continues an inlet's profile: the scene "
                             "has no boundaries entry of type inlet")
        v = inlet_velocity(inlets[0], x, scene.dim)
    return v


def _inside(scene: Scene, x: np.ndarray) -> np.ndarray:
    """Points inside the fluid box (default the domain), not in wall layers."""
    lo, hi = np.asarray(scene.domain.lo, float), np.asarray(scene.domain.hi, float)
    fb = scene.initial.fluid_box
    ok = np.all((x > lo) & (x < hi), axis=1)
    return ok if fb is None else ok & np.all((x > np.asarray(fb.lo)) & (x < np.asarray(fb.hi)), axis=1)


def box_lattice(scene: Scene) -> ParticleSet:
    """Cell-centred lattice at spacing dx: fluid in ``initial.fluid_box`` (default the
    domain), wall layers of thickness >= R = 3h outside the faces in ``initial.walls``
    (their index is the particle ``group``; corners go to the first side listed).
    Masses make the summation density of a perfect lattice exactly rho0 (or the density
    of the initial pressure), so a rest state starts at p = p_back."""
    ini = scene.initial
    lo = np.asarray(scene.domain.lo, float)
    hi = np.asarray(scene.domain.hi, float)
    L = hi - lo
    dx = scene.dx
    counts = np.rint(L / dx).astype(int)
    for k in range(scene.dim):
        if abs(counts[k] * dx - L[k]) > 1e-9 * L[k] and (scene.domain.periodic[k] or ini.walls):
            raise SceneError(f"key 'dx': {dx:g} m does not divide the length {L[k]:g} m of axis {k} "
                             "(periodic or walled); choose dx = L / n")
    nlay = int(math.ceil(get_kernel(scene.kernel).support * scene.h / dx - 1e-9))
    below = np.zeros(scene.dim, int)
    above = np.zeros(scene.dim, int)
    for w in ini.walls:
        k = "xyz".index(w.side[0])
        (below if w.side[1] == "-" else above)[k] = nlay
    for b in scene.boundaries:  # walls continue alongside the buffer layers
        k = "xyz".index(b.axis)
        (below if b.normal[k] > 0 else above)[k] = nlay
    axes = [lo[k] + (np.arange(-below[k], counts[k] + above[k]) + 0.5) * dx for k in range(scene.dim)]
    x = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, scene.dim)
    inside = np.all((x > lo) & (x < hi), axis=1)
    group = np.full(len(x), -1, np.int32)
    for gi, w in reversed(list(enumerate(ini.walls))):
        k = "xyz".index(w.side[0])
        out = x[:, k] < lo[k] if w.side[1] == "-" else x[:, k] > hi[k]
        group[out] = gi
    fb = ini.fluid_box
    fluid = inside if fb is None else inside & np.all((x > np.asarray(fb.lo)) & (x < np.asarray(fb.hi)), axis=1)
    if ini.pipe is not None:
        ax = "xyz".index(ini.pipe.axis)
        rel = x - np.asarray(ini.pipe.centre, float)
        rel[:, ax] = 0.0
        r = np.linalg.norm(rel, axis=1)
        r0, r1 = ini.pipe.inner_radius, ini.pipe.radius
        fluid &= (r < r1) & (r > r0)
        wall = ((r >= r1) & (r < r1 + nlay * dx)) | ((r <= r0) & (r > r0 - nlay * dx))
        group[wall & (group < 0)] = len(ini.walls)
    keep = fluid | (group >= 0)
    x, group, fluid = x[keep], group[keep], fluid[keep]
    if ini.perturb > 0:
        rng = np.random.default_rng(ini.seed)
        x[fluid] += ini.perturb * dx * rng.uniform(-1, 1, (int(fluid.sum()), scene.dim))
    # each particle's phase: initial.phase, overridden by initial.regions (walls too, so
    # a wall takes the phase of the fluid beside it)
    iphase = region_phases(scene, x)
    col = lambda k: np.array([getattr(p, k) for p in scene.phases], float)[iphase]
    rho0, gamma, c = col("rho0"), col("gamma"), col("c")
    rho = rho0.copy()
    dp = _exact_pressure(scene, x)
    if dp is not None:  # invert eq 7 for the density that carries p_back + dp
        dp = np.where(fluid, dp, 0.0)
        rho = rho0 * (1.0 + gamma * dp / (rho0 * c**2)) ** (1.0 / gamma)
    mass_of = mass_function(scene)
    m = mass_of(iphase, rho)
    v = _initial_velocity(scene, x)
    for r, inside in zip(ini.regions, region_masks(scene, x)):
        if r.velocity is not None:
            v[inside] = r.velocity
    v = np.where(fluid[:, None], v, 0.0)
    for gi, w in enumerate(ini.walls):
        if w.velocity is not None:
            v[group == gi] = w.velocity
    kind = np.where(fluid, Kind.FLUID, Kind.WALL).astype(np.int8)
    ps = ParticleSet.create(x, m, v=v, rho=rho, phase=iphase, kind=kind)
    if ini.walls or ini.pipe is not None:
        ps.extra["group"] = group
    if scene.boundaries:
        n = ps.n
        ps.extra.update(patch=np.full(n, -1, np.int16), marker_id=np.full(n, -1, np.int64),
                        normal=np.zeros((n, scene.dim)), u_imposed=np.zeros((n, scene.dim)),
                        u_ref=np.zeros((n, scene.dim)), p_ref=np.zeros(n), recycle=np.zeros(n, np.int8))
        ps.append(permeable_particles(scene, ps.next_id, mass_of))
    return ps


def initial_particles(scene: Scene, scene_path: Path | None = None) -> ParticleSet:
    return prepare(scene, scene_path)[1]


def prepare(scene: Scene, scene_path: Path | None = None) -> tuple[Scene, ParticleSet, list | None]:
    """The scene (boundaries placed, for a geometry particle file), its initial particles
    and the file's patch table (None for a box lattice or a plain particle file)."""
    if scene.initial.fill == "box":
        if scene.geometry is not None:
            raise SceneError("key 'initial': the scene has a geometry, so its particles come from "
                             "`airblast lattice` / `airblast pack`; pass --particles FILE (e.g. "
                             "results/<scene>/pack/packed.h5) or set initial.fill: file and initial.path")
        return scene, box_lattice(scene), None
    path = Path(scene.initial.path)
    if not path.is_absolute() and scene_path is not None:
        path = scene_path.parent / path
    if not path.exists():
        raise SceneError(f"key 'initial.path': particle file {path} does not exist")
    ps, attrs = read_snapshot(path)
    if ps.dim != scene.dim:
        raise SceneError(f"{path}: {ps.dim}D particles for a dim = {scene.dim} scene")
    lo, hi = np.asarray(scene.domain.lo), np.asarray(scene.domain.hi)
    out = ~np.all((ps.x >= lo) & (ps.x <= hi), axis=1)
    if out.any():
        raise SceneError(f"key 'domain': {int(out.sum())} particles of {path} lie outside the domain box "
                         f"(particles span {ps.x.min(0).tolist()} .. {ps.x.max(0).tolist()} m); enlarge domain.lo/hi")
    if "patches" not in attrs:
        return scene, ps, None
    patches = json.loads(attrs["patches"])
    scene = resolve_boundaries(scene, patches, str(path))
    return scene, lattice_to_solver(scene, ps, patches, mass_function(scene)), patches


def solve(scene_path, out, *, restart: bool = False, overrides: dict | None = None,
          progress: bool = True, max_steps: int | None = None) -> RunStats:
    scene_path = Path(scene_path)
    scene = load_scene(scene_path, overrides)
    # also on restart: a geometry particle file places the boundaries
    scene, ps, patches = prepare(scene, scene_path)
    cfg = solver_config(scene, patches)
    stats = run(cfg, None if restart else ps, out, restart=restart, scene_yaml=scene.to_yaml(),
                progress=progress, max_steps=max_steps)
    if world().rank == 0:  # under mpiexec every rank returns here; rank 0 wrote the files
        write_json_atomic(Path(out) / "solve.json", run_summary(out, stats, scene))
    return stats


def run_summary(rundir, stats: RunStats, scene: Scene) -> dict:
    """Figures of a finished run (RUNDIR/solve.json): speed, and the fluid mass balance
    per phase from the first and last snapshot and the mass through each patch:
    m_end - m_0 - sum(inflow - outflow) should be round-off (particles are only
    converted, created and deleted at permeable patches, or excluded after going through
    a wall: boundary_mass["excluded"], ``excluded_particles``)."""
    snaps = sorted((Path(rundir) / "snapshots").glob("snap_*.h5"))
    (p0, _), (p1, a1) = read_snapshot(snaps[0]), read_snapshot(snaps[-1])
    flux = json.loads(a1.get("boundary_mass", "{}"))
    fluid_mass = lambda ps: {ph.name: float(ps.m[(ps.kind == Kind.FLUID) & (ps.phase == k)].sum())
                             for k, ph in enumerate(scene.phases)}
    m0, m1 = fluid_mass(p0), fluid_mass(p1)
    net = float(sum(flux.values()))
    start = sum(m0.values())
    imbalance = sum(m1.values()) - start - net
    return {"scene": scene.name, "n_particles": stats.n_particles, "n_steps": stats.n_steps,
            "wall_s": stats.wall_s, "particle_steps_per_s": stats.particle_steps_per_s,
            "pairs_per_s": stats.pairs_per_s, "t_end": float(a1["time"]), "snapshots": len(snaps),
            "fluid_mass_start": m0, "fluid_mass_end": m1, "boundary_mass": flux,
            "mass_imbalance": imbalance,
            "mass_imbalance_rel": imbalance / max(start, 1e-300),
            "excluded_particles": int(a1.get("excluded_particles", 0)),
            "excluded_mass_rel": (0.0 - flux.get("excluded", 0.0)) / max(start, 1e-300)}
