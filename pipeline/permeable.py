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
            damping_time=b.damping_time or 20.0 * R / c))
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
        delta = vel.boundary_layer or 0.1 * (b.r_out - b.r_in)
        C = profiles.swirl_scale(vel.swirl, b.r_in, b.r_out, delta, vel.profile, vel.U)
        ut = C * profiles.swirl_shape(r, b.r_in, b.r_out, delta)
        e_r = rel / np.maximum(r, 1e-300)[:, None]
        e_t = np.cross(n, e_r)
        u += ut[:, None] * e_t
    return u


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
