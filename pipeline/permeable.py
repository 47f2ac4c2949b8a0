"""Markers and buffer particles of a scene's permeable patches (inlets, outlets), with
their imposed inlet velocities; the solver side is solver.boundaries.permeable."""

from __future__ import annotations

import math

import numpy as np

from solver.boundaries import profiles
from solver.config import PermeablePatch
from solver.kernels import get_kernel
from solver.particles import Kind, ParticleSet

from .scene import Permeable, Scene, SceneError


def patch_configs(scene: Scene) -> tuple[PermeablePatch, ...]:
    out = []
    for b in scene.boundaries:
        k = "xyz".index(b.axis)
        iphase = scene.phase_index(b.phase)
        c = scene.phases[iphase].c
        R = get_kernel(scene.kernel).support * scene.h
        out.append(PermeablePatch(
            name=b.name, kind=0 if b.type == "inlet" else 1, axis=k, sign=1 if b.normal[k] > 0 else -1,
            position=b.position, phase=iphase, region_lo=tuple(b.region.lo), region_hi=tuple(b.region.hi),
            pressure=0.0 if b.pressure is None else b.pressure,
            damping_time=b.damping_time or 20.0 * R / c,
            centre=None if b.r_out is None else tuple(b.centre or [0.0] * scene.dim),
            r_in=b.r_in, r_out=b.r_out, ramp=None if b.velocity is None else b.velocity.ramp))
    return tuple(out)


def inlet_velocity(b: Permeable, x: np.ndarray, dim: int) -> np.ndarray:
    """Imposed velocity at points x of patch b: axial profile along the normal plus the
    Rankine-like swirl (3D) scaled by eq 12 (solver.boundaries.profiles)."""
    vel = b.velocity
    k = "xyz".index(b.axis)
    n = np.asarray(b.normal, float)
    u = np.zeros((len(x), dim))
    if dim == 2:
        j = 1 - k
        lo, hi = b.region.lo[j], b.region.hi[j]
        eta = (x[:, j] - lo) / (hi - lo)
        u += np.outer(profiles.channel_profile(eta, vel.profile, vel.U), n)
        return u
    centre = np.asarray(b.centre if b.centre is not None else [0.0] * 3, float)
    rel = x - centre
    rel -= np.outer(rel @ n, n)
    r = np.linalg.norm(rel, axis=1)
    uz = profiles.axial_profile(r, b.r_in, b.r_out, vel.profile, vel.U)
    u += np.outer(uz, n)
    if vel.swirl != 0.0:
        ut = inlet_swirl(b, r)
        e_r = rel / np.maximum(r, 1e-300)[:, None]
        e_t = np.cross(n, e_r)
        u += ut[:, None] * e_t
    return u


def inlet_swirl(b: Permeable, r: np.ndarray) -> np.ndarray:
    """Circumferential velocity u_theta(r) of patch b's imposed swirl (3D annulus/pipe)."""
    vel = b.velocity
    delta = vel.boundary_layer or 0.1 * (b.r_out - b.r_in)
    C = profiles.swirl_scale(vel.swirl, b.r_in, b.r_out, delta, vel.profile, vel.U)
    return C * profiles.swirl_shape(r, b.r_in, b.r_out, delta)


def _in_face(b: Permeable, x: np.ndarray, dim: int) -> np.ndarray:
    k = "xyz".index(b.axis)
    ok = np.ones(len(x), bool)
    for j in range(dim):
        if j != k:
            ok &= (x[:, j] > b.region.lo[j]) & (x[:, j] < b.region.hi[j])
    if dim == 3 and b.r_out is not None:
        n = np.asarray(b.normal, float)
        rel = x - np.asarray(b.centre or [0.0] * 3, float)
        rel -= np.outer(rel @ n, n)
        r = np.linalg.norm(rel, axis=1)
        ok &= (r >= b.r_in) & (r <= b.r_out)
    return ok


def permeable_particles(scene: Scene, first_id: int, mass_of) -> ParticleSet | None:
    """Markers (on the plane, on the global lattice's in-plane nodes) and buffers
    (ceil(R/dx) layers behind it) of every patch; ``mass_of(phase, rho)`` gives the mass
    the fluid of that phase has on the lattice."""
    if not scene.boundaries:
        return None
    dim, dx = scene.dim, scene.dx
    R = get_kernel(scene.kernel).support * scene.h
    nlay = int(math.ceil(R / dx - 1e-9))
    lo = np.asarray(scene.domain.lo, float)
    hi = np.asarray(scene.domain.hi, float)
    parts = []
    for ip, b in enumerate(scene.boundaries):
        k = "xyz".index(b.axis)
        sign = 1 if b.normal[k] > 0 else -1
        axes = []
        for j in range(dim):
            if j == k:
                axes.append(np.array([0.0]))
            else:
                n = int(round((hi[j] - lo[j]) / dx))
                axes.append(lo[j] + (np.arange(n) + 0.5) * dx)
        face = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
        face[:, k] = b.position
        face = face[_in_face(b, face, dim)]
        if len(face) == 0:
            raise SceneError(f"boundaries patch {b.name!r}: its region holds no lattice node at "
                             f"dx = {dx:g} m (no markers, no buffers); check region lo/hi")
        iphase = scene.phase_index(b.phase)
        ph = scene.phases[iphase]
        layers = [face - sign * (l + 0.5) * dx * np.eye(dim)[k] for l in range(nlay)]
        buf = np.concatenate(layers)
        u_face = inlet_velocity(b, face, dim) if b.type == "inlet" else np.zeros_like(face)
        p0 = b.pressure if b.type == "outlet" else ph.p_back
        xs = np.concatenate([face, buf])
        kind = np.concatenate([np.full(len(face), Kind.MARKER), np.full(len(buf), Kind.BUFFER)]).astype(np.int8)
        v = np.concatenate([u_face, np.tile(u_face, (nlay, 1))])
        rho = np.full(len(xs), ph.rho0)
        ps = ParticleSet.create(xs, mass_of(iphase, ph.rho0), v=v, rho=rho, phase=iphase, kind=kind,
                                first_id=first_id)
        ps.p[:] = p0
        first_id += ps.n
        mid = ps.id[: len(face)]
        normal = np.zeros((ps.n, dim))
        normal[: len(face)] = b.normal
        ps.extra.update(
            patch=np.full(ps.n, ip, np.int16),
            marker_id=np.concatenate([np.full(len(face), -1), np.tile(mid, nlay)]).astype(np.int64),
            normal=normal,
            u_imposed=v.copy(),
            u_ref=v.copy(),
            p_ref=np.full(ps.n, p0),
            # inlet buffers are recycled upstream when they enter (solver.boundaries.permeable)
            recycle=(kind == Kind.BUFFER).astype(np.int8) * (b.type == "inlet"))
        parts.append(ps)
    out = parts[0]
    for p in parts[1:]:
        out.append(p)
    return out


def resolve_boundaries(scene: Scene, patches: list[dict], source: str) -> Scene:
    """The scene with every boundary's plane (axis, position, normal, region, centre,
    r_in, r_out) taken from the patch of the same name in a particle file of
    `airblast lattice` / `airblast pack` (``patches``: its patch table). Each
    permeable patch of the file needs a scene entry and vice versa."""
    by_name = {p["name"]: p for p in patches}
    listed = {b.name for b in scene.boundaries}
    for p in patches:
        if p["role"] in ("inlet", "outlet") and p["name"] not in listed:
            raise SceneError(f"{source}: permeable patch {p['name']!r} ({p['role']}) has no entry in the "
                             "scene's boundaries; add one with its name, type and velocity or pressure")
    rows = []
    for b in scene.boundaries:
        row = b.model_dump()
        rows.append(row)
        if b.axis is not None and b.position is not None and b.normal is not None and b.region is not None:
            continue
        where = f"boundaries patch {b.name!r}"
        p = by_name.get(b.name)
        if p is None or p["role"] not in ("inlet", "outlet"):
            known = [q["name"] for q in patches if q["role"] in ("inlet", "outlet")]
            raise SceneError(f"{where}: {source} has no permeable patch of this name (it has {known})")
        if p["role"] != b.type:
            raise SceneError(f"{where}: type {b.type!r}, but the geometry's patch is an {p['role']}")
        n = np.asarray(p["normal"], float)
        k = int(np.argmax(np.abs(n)))
        if abs(abs(n[k]) - 1.0) > 1e-6:
            raise SceneError(f"{where}: the patch normal {n.round(4).tolist()} is not a coordinate axis; "
                             "the solver's permeable patches are axis-aligned planes")
        centre = np.asarray(p["centre"], float)
        r_in, r_out = p["r_in"], p["r_out"]
        lo, hi = centre - r_out, centre + r_out
        lo[k] = hi[k] = centre[k]
        normal = [0.0] * scene.dim
        normal[k] = float(np.sign(n[k]))
        row.update(axis="xyz"[k], position=float(centre[k]), normal=normal,
                   region={"lo": lo.tolist(), "hi": hi.tolist()}, centre=centre.tolist(),
                   r_in=r_in, r_out=r_out)
    data = scene.model_dump(mode="json")
    data["boundaries"] = rows
    try:
        return Scene.model_validate(data)
    except ValueError as e:
        raise SceneError(f"{source}: the scene's boundaries placed from the geometry's patches: {e}") from e


def lattice_to_solver(scene: Scene, ps: ParticleSet, patches: list[dict], mass_of) -> ParticleSet:
    """Turn a particle file of `airblast lattice` / `airblast pack` (kinds and patch
    ``group`` per particle) into the solver's permeable-boundary layout: each marker
    and buffer gets its patch index, each buffer the id of its marker (the nearest in
    the plane), markers and buffers the imposed inlet velocity (eq 12 profiles) or the
    outlet pressure; masses follow ``mass_of(phase, rho)`` (the lattice's for the
    scene's density scheme). ``scene`` has resolved boundaries (:func:`resolve_boundaries`)."""
    from scipy.spatial import cKDTree

    dim = scene.dim
    name_of = {p["group"]: p["name"] for p in patches}
    index = {b.name: i for i, b in enumerate(scene.boundaries)}
    group = ps.extra["group"]
    n = ps.n
    patch = np.full(n, -1, np.int16)
    marker_id = np.full(n, -1, np.int64)
    u_imp = np.zeros((n, dim))
    p_ref = np.zeros(n)
    normal = np.zeros((n, dim))
    wall = np.flatnonzero(ps.kind == Kind.WALL)
    if "normal" in ps.extra:  # the lattice's wall normals: each wall's Adami state sums its own side
        normal[wall] = ps.extra["normal"][wall, :dim]
    perm = (ps.kind == Kind.MARKER) | (ps.kind == Kind.BUFFER)
    for g in np.unique(group[perm]):
        b = scene.boundaries[index[name_of[int(g)]]]
        ip = index[b.name]
        k = "xyz".index(b.axis)
        rows = np.flatnonzero(perm & (group == g))
        mk = rows[ps.kind[rows] == Kind.MARKER]
        bf = rows[ps.kind[rows] == Kind.BUFFER]
        patch[rows] = ip
        normal[rows] = b.normal
        iphase = scene.phase_index(b.phase)
        ps.phase[rows] = iphase
        if b.type == "inlet":
            u_imp[mk] = inlet_velocity(b, ps.x[mk], dim)
        _, q = cKDTree(np.delete(ps.x[mk], k, axis=1)).query(np.delete(ps.x[bf], k, axis=1))
        marker_id[bf] = ps.id[mk[q]]
        u_imp[bf] = u_imp[mk[q]]
        p_ref[rows] = b.pressure if b.type == "outlet" else scene.phases[iphase].p_back
    # a wall particle takes the phase of the nearest fluid, as in a box lattice: its
    # Adami state (terms.walls) inverts that phase's EOS, and a gas-phase wall would push
    # liquid with p / rho_gas^2, rho_l / rho_g times too hard
    fluid = np.flatnonzero(ps.kind == Kind.FLUID)
    if wall.size and fluid.size:
        _, q = cKDTree(ps.x[fluid]).query(ps.x[wall])
        ps.phase[wall] = ps.phase[fluid[q]]
    ps.rho[:] = np.asarray([p.rho0 for p in scene.phases])[ps.phase]
    ps.m[:] = mass_of(ps.phase, ps.rho)
    ps.vol[:] = ps.m / ps.rho
    ps.p[perm] = p_ref[perm]
    start = np.array([1.0 if b.velocity is None or b.velocity.ramp is None else 0.0 for b in scene.boundaries])
    scale = np.where(patch >= 0, start[np.maximum(patch, 0)], 0.0)  # a ramped inlet starts at rest
    ps.v[:] = np.where(perm[:, None], u_imp * scale[:, None], 0.0)
    ps.extra.update(patch=patch, marker_id=marker_id, normal=normal, u_imposed=u_imp,
                    u_ref=ps.v.copy(), p_ref=p_ref,
                    recycle=((ps.kind == Kind.BUFFER) & np.isin(patch, [index[b.name] for b in scene.boundaries
                                                                        if b.type == "inlet"])).astype(np.int8))
    return ps
