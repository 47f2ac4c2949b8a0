"""The solve stage: scene -> solver parameters and initial particles -> run directory."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from solver.config import PhaseTable, ShiftingParams, SolverConfig
from solver.io import read_snapshot
from solver.kernels import get_kernel
from solver.neighbours import Box
from solver.particles import Kind, ParticleSet
from solver.run import RunStats, run

from .scene import Scene, SceneError, load_scene


def solver_config(scene: Scene) -> SolverConfig:
    sh = scene.physics.shifting
    t = scene.time
    return SolverConfig(
        dim=scene.dim, dx=scene.dx, h=scene.h,
        box=Box.make(scene.domain.lo, scene.domain.hi, scene.domain.periodic),
        phases=PhaseTable.from_rows([p.model_dump() for p in scene.phases]),
        t_end=t.t_end, output_interval=t.output_interval, kernel=scene.kernel,
        viscosity=scene.physics.viscosity, density=scene.physics.density, delta=scene.physics.delta,
        gravity=None if scene.physics.gravity is None else tuple(scene.physics.gravity),
        surface_tension=scene.physics.surface_tension,
        shifting=ShiftingParams(sh.A, sh.n, sh.max_displacement, sh.velocity_correction) if sh.enabled else None,
        C=(t.C1, t.C2, t.C3, t.C4), dt_fixed=t.dt_fixed, dt_collapse=t.dt_collapse,
        checkpoint_every=scene.output.checkpoint_every, keep_checkpoints=scene.output.keep_checkpoints,
        sort_every=scene.output.sort_every, output_fields=tuple(scene.output.fields),
    )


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


def _exact_pressure(scene: Scene, x: np.ndarray) -> np.ndarray | None:
    """The analytic pressure of the initial flow, or None where it is uniform."""
    prof = scene.initial.velocity
    if prof.profile != "taylor_green" or not prof.pressure:
        return None
    lo = np.asarray(scene.domain.lo)
    L = np.asarray(scene.domain.hi) - lo
    rho0 = scene.phases[scene.phase_index(scene.initial.phase)].rho0
    X, Y = 4 * np.pi * (x[:, 0] - lo[0]) / L[0], 4 * np.pi * (x[:, 1] - lo[1]) / L[1]
    return -0.25 * rho0 * prof.U**2 * (np.cos(X) + np.cos(Y))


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
    return v


def box_lattice(scene: Scene) -> ParticleSet:
    """Cell-centred lattice filling the domain at spacing dx. The mass makes the
    summation density of a perfect lattice exactly rho0, so the rest state has p = p_back."""
    lo = np.asarray(scene.domain.lo)
    L = np.asarray(scene.domain.hi) - lo
    counts = np.rint(L / scene.dx).astype(int)
    for k in range(scene.dim):
        if scene.domain.periodic[k] and abs(counts[k] * scene.dx - L[k]) > 1e-9 * L[k]:
            raise SceneError(f"key 'dx': {scene.dx:g} m does not divide the periodic length "
                             f"{L[k]:g} m of axis {k}; choose dx = L / n")
    axes = [lo[k] + (np.arange(counts[k]) + 0.5) * scene.dx for k in range(scene.dim)]
    x = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, scene.dim)
    ini = scene.initial
    if ini.perturb > 0:
        rng = np.random.default_rng(ini.seed)
        x += ini.perturb * scene.dx * rng.uniform(-1, 1, x.shape)
    iphase = scene.phase_index(ini.phase)
    ph = scene.phases[iphase]
    rho = np.full(len(x), ph.rho0)
    dp = _exact_pressure(scene, x)
    if dp is not None:  # invert eq 7 for the density that carries p_back + dp
        rho = ph.rho0 * (1.0 + ph.gamma * dp / (ph.rho0 * ph.c**2)) ** (1.0 / ph.gamma)
    m = rho / lattice_kernel_sum(scene.dim, scene.h, scene.dx, scene.kernel)
    return ParticleSet.create(x, m, v=_initial_velocity(scene, x), rho=rho, phase=iphase, kind=Kind.FLUID)


def initial_particles(scene: Scene, scene_path: Path | None = None) -> ParticleSet:
    if scene.initial.fill == "box":
        return box_lattice(scene)
    path = Path(scene.initial.path)
    if not path.is_absolute() and scene_path is not None:
        path = scene_path.parent / path
    if not path.exists():
        raise SceneError(f"key 'initial.path': particle file {path} does not exist")
    ps, _ = read_snapshot(path)
    return ps


def solve(scene_path, out, *, restart: bool = False, overrides: dict | None = None,
          progress: bool = True, max_steps: int | None = None) -> RunStats:
    scene_path = Path(scene_path)
    scene = load_scene(scene_path, overrides)
    cfg = solver_config(scene)
    ps = None if restart else initial_particles(scene, scene_path)
    return run(cfg, ps, out, restart=restart, scene_yaml=scene.to_yaml(), progress=progress,
               max_steps=max_steps)
