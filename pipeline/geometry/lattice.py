"""Cartesian lattice filling the fluid volume and the wall shell, with phases,
permeable-boundary markers and buffers, in the solver's particle layout.

* fluid: cell-centred lattice points origin + (ijk + 1/2) dx inside the fluid
  surface (column scan, :func:`pipeline.geometry.inside.lattice_inside`); phase
  per region (liquid inside the liquid-duct region, gas elsewhere);
* wall (kind 1): lattice points inside the wall shell (``airblast offset``);
* buffer (kind 2): lattice points in the prism of depth R behind each permeable
  patch; marker (kind 3): one layer on the patch plane, a square grid of spacing
  dx (aligned with the lattice when the patch is axis-aligned).

The lattice origin is placed so that an axis-aligned planar patch at the lower
end of the fluid's bounding box lies halfway between two lattice planes.
Extra per-particle fields: ``group`` (int32; the patch id: the nearest wall patch
for wall particles, the patch for markers and buffers, 0 for fluid) and
``normal`` ((N, 3) unit vector pointing *into the fluid domain*: the patch
normal for markers and buffers, the nearest wall face's for wall particles, 0
for fluid).

References
----------
Chaussonnet et al. (2020), sections 2-3 (markers and buffers after Braun et al.
2015; wall particle layers of thickness R after Takeda 1994 / Morris 1997);
validation-data.md section 0.1 (lattice kernel sums).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from solver.particles import Kind, ParticleSet

from .inside import TriGrid, closest, contains_binned, lattice_inside, lattice_points
from .offset import patch_prism
from .patches import PatchedMesh


@dataclass
class PhaseSpec:
    """Phase assignment: ``regions`` = list of (phase index, closed triangles or
    (lo, hi) box), first match wins, else ``default``."""

    default: int = 0
    regions: list = field(default_factory=list)
    rho0: list = field(default_factory=lambda: [1.0])


@dataclass
class LatticeResult:
    particles: ParticleSet
    origin: np.ndarray
    shape: tuple
    counts: dict
    volumes: dict


def lattice_frame(fluid: PatchedMesh, shell_tri: np.ndarray | None, dx: float, pad: float):
    lo_f = fluid.vertices.min(0)
    lo = lo_f - pad if shell_tri is None else np.minimum(lo_f - pad, shell_tri.reshape(-1, 3).min(0))
    hi = fluid.vertices.max(0) + pad
    if shell_tri is not None:
        hi = np.maximum(hi, shell_tri.reshape(-1, 3).max(0))
    origin = lo_f - np.ceil((lo_f - lo) / dx) * dx
    shape = tuple(int(s) for s in np.ceil((hi - origin) / dx) + 1)
    return origin, shape


def patch_frame(n: np.ndarray):
    """Two unit tangents of a plane of normal n: coordinate axes when n is one."""
    a = int(np.argmax(np.abs(n)))
    if abs(abs(n[a]) - 1.0) < 1e-9:
        t = [k for k in range(3) if k != a]
        e = np.eye(3)
        return e[t[0]], e[t[1]]
    t1 = np.cross(n, np.eye(3)[int(np.argmin(np.abs(n)))])
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def markers_on_patch(fluid: PatchedMesh, group: int, dx: float, origin: np.ndarray):
    """Marker positions on a planar patch (grid of spacing dx in the plane, points
    inside the patch's triangles) and the patch's inward unit normal."""
    sel = fluid.group == group
    tri = fluid.triangles[sel]
    nrm = (fluid.face_normals()[sel] * fluid.areas()[sel][:, None]).sum(0)
    nrm /= np.linalg.norm(nrm)
    dev = np.abs((tri.reshape(-1, 3) - tri[0, 0]) @ nrm).max()
    if dev > 1e-3 * dx:
        raise ValueError(f"permeable patch {fluid.names[group - 1]!r} is not planar "
                         f"(deviation {dev:.3g} m > 1e-3 dx); markers need planar patches")
    t1, t2 = patch_frame(nrm)
    p0 = tri[0, 0]
    uv = np.stack([(tri - p0) @ t1, (tri - p0) @ t2], axis=-1)       # (m, 3, 2)
    o1, o2 = (origin - p0) @ t1, (origin - p0) @ t2                  # lattice-aligned offsets
    lo, hi = uv.reshape(-1, 2).min(0), uv.reshape(-1, 2).max(0)
    i0, i1 = math.floor((lo[0] - o1) / dx - 0.5), math.ceil((hi[0] - o1) / dx - 0.5)
    j0, j1 = math.floor((lo[1] - o2) / dx - 0.5), math.ceil((hi[1] - o2) / dx - 0.5)
    gu = o1 + (np.arange(i0, i1 + 1) + 0.5) * dx
    gv = o2 + (np.arange(j0, j1 + 1) + 0.5) * dx
    U, V = np.meshgrid(gu, gv, indexing="ij")
    q = np.column_stack([U.ravel(), V.ravel()])
    inside = np.zeros(len(q), bool)
    a, b, c = uv[:, 0], uv[:, 1], uv[:, 2]
    for k in range(len(uv)):           # patches are small: a loop over their triangles
        lo_k, hi_k = uv[k].min(0), uv[k].max(0)
        cand = np.flatnonzero(~inside & np.all((q >= lo_k) & (q <= hi_k), axis=1))
        if not len(cand):
            continue
        p = q[cand]
        d = lambda x, y: (x[0] - p[:, 0]) * (y[1] - p[:, 1]) - (x[1] - p[:, 1]) * (y[0] - p[:, 0])
        w0, w1, w2 = d(b[k], c[k]), d(c[k], a[k]), d(a[k], b[k])
        ok = ((w0 >= 0) & (w1 >= 0) & (w2 >= 0)) | ((w0 <= 0) & (w1 <= 0) & (w2 <= 0))
        inside[cand[ok]] = True
    q = q[inside]
    return p0 + q[:, :1] * t1 + q[:, 1:] * t2, -nrm


def _phase_of(x: np.ndarray, spec: PhaseSpec) -> np.ndarray:
    ph = np.full(len(x), spec.default, np.int8)
    done = np.zeros(len(x), bool)
    for idx, region in spec.regions:
        if isinstance(region, tuple):
            lo, hi = (np.asarray(r) for r in region)
            sel = np.all((x >= lo) & (x <= hi), axis=1)
        else:
            sel = contains_binned(region, x)
        sel &= ~done
        ph[sel] = idx
        done |= sel
    return ph


def build_lattice(fluid: PatchedMesh, shell_tri: np.ndarray, dx: float, R: float,
                  phases: PhaseSpec, *, wall_phase: int | None = None) -> LatticeResult:
    """Fluid, wall, buffer and marker particles (see the module docstring)."""
    origin, shape = lattice_frame(fluid, shell_tri, dx, pad=R + 2 * dx)
    flat_f = lattice_inside(fluid.triangles, origin, dx, shape)
    flat_w = lattice_inside(shell_tri, origin, dx, shape)
    taken = np.zeros(int(np.prod(shape)), bool)
    taken[flat_f] = True
    flat_w = flat_w[~taken[flat_w]]
    taken[flat_w] = True
    xf = lattice_points(flat_f, origin, dx, shape)
    xw = lattice_points(flat_w, origin, dx, shape)
    # buffers and markers per permeable patch
    xb, gb, nb_, xm, gm, nm = [], [], [], [], [], []
    for g in fluid.permeable_groups():
        if not np.any(fluid.group == g):
            raise ValueError(f"permeable patch {fluid.names[g - 1]!r} has no faces")
        pv, pf = patch_prism(fluid, g, R, 0.0)
        flat_b = lattice_inside(pv[pf], origin, dx, shape)
        flat_b = flat_b[~taken[flat_b]]
        taken[flat_b] = True
        m, n_in = markers_on_patch(fluid, g, dx, origin)
        if len(flat_b) == 0 or len(m) == 0:
            raise ValueError(f"permeable patch {fluid.names[g - 1]!r} got no buffer or marker particles at dx = {dx:g} m")
        xb.append(lattice_points(flat_b, origin, dx, shape))
        gb.append(np.full(len(flat_b), g))
        nb_.append(np.tile(n_in, (len(flat_b), 1)))
        xm.append(m)
        gm.append(np.full(len(m), g))
        nm.append(np.tile(n_in, (len(m), 1)))
    # walls continue alongside the buffer layers (as around a box lattice's inlets), or
    # fluid pushed out radially at a patch rim (swirl) would leave through the buffer zone
    collar = [_collar(fluid.patch_plane(g), origin, dx, shape, R) for g in fluid.permeable_groups()]
    flat_c = np.unique(np.concatenate(collar))
    flat_c = flat_c[~taken[flat_c]]
    taken[flat_c] = True
    xw = np.concatenate([xw, lattice_points(flat_c, origin, dx, shape)])
    xb, gb, nb_ = np.concatenate(xb), np.concatenate(gb), np.concatenate(nb_)
    xm, gm, nm = np.concatenate(xm), np.concatenate(gm), np.concatenate(nm)
    # wall particles: nearest wall face -> group and normal (into the fluid)
    walls = fluid.submesh(fluid.wall_groups())
    grid = TriGrid(walls.triangles, cell=max((R + 2 * dx) / 3, dx), reach=R + 2 * dx)
    d, t, c = closest(grid, xw, R + 2 * dx)
    gw = np.where(t >= 0, walls.group[np.maximum(t, 0)], 0)
    nw = c - xw
    nw /= np.maximum(np.linalg.norm(nw, axis=1, keepdims=True), 1e-300)
    nw[t < 0] = 0.0
    # phases
    phf = _phase_of(xf, phases)
    # marker/buffer phase: that of the fluid just inside the patch
    phb = _phase_of(_inward(xb, nb_, dx, R), phases)
    phm = _phase_of(xm + nm * 0.5 * dx, phases)
    wp = phases.default if wall_phase is None else wall_phase
    x = np.concatenate([xf, xw, xb, xm])
    kind = np.concatenate([np.full(len(xf), Kind.FLUID), np.full(len(xw), Kind.WALL),
                           np.full(len(xb), Kind.BUFFER), np.full(len(xm), Kind.MARKER)]).astype(np.int8)
    phase = np.concatenate([phf, np.full(len(xw), wp, np.int8), phb, phm]).astype(np.int8)
    rho0 = np.asarray(phases.rho0, float)[phase]
    ps = ParticleSet.create(x, rho0 * dx**3, rho=rho0, phase=phase, kind=kind)
    ps.extra["group"] = np.concatenate([np.zeros(len(xf), np.int32), gw.astype(np.int32),
                                        gb.astype(np.int32), gm.astype(np.int32)])
    ps.extra["normal"] = np.concatenate([np.zeros_like(xf), nw, nb_, nm])
    counts = {"fluid": len(xf), "wall": len(xw), "buffer": len(xb), "marker": len(xm), "total": ps.n}
    for k in range(len(phases.rho0)):
        counts[f"fluid_phase{k}"] = int((phf == k).sum())
    vols = {"fluid_lattice": len(xf) * dx**3, "fluid_mesh": fluid.volume(),
            "shell_lattice": len(xw) * dx**3}
    return LatticeResult(ps, origin, shape, counts, vols)


def _collar(plane: dict, origin, dx: float, shape, R: float) -> np.ndarray:
    """Flat lattice indices of the ring of width R around a disc or annular patch,
    behind its plane to depth R: r_out < r < r_out + R, and r_in - R < r < r_in for an
    annulus (in-plane radius about the patch centre)."""
    c, n = np.asarray(plane["centre"]), np.asarray(plane["normal"])
    r_in, r_out = plane["r_in"], plane["r_out"]
    lo = np.floor((c - r_out - 2 * R - origin) / dx).astype(int).clip(0, np.asarray(shape) - 1)
    hi = np.ceil((c + r_out + 2 * R - origin) / dx).astype(int).clip(0, np.asarray(shape) - 1)
    ijk = np.stack(np.meshgrid(*[np.arange(a, b + 1) for a, b in zip(lo, hi)], indexing="ij"), -1).reshape(-1, 3)
    x = origin + (ijk + 0.5) * dx
    rel = x - c
    s = rel @ n  # < 0 behind the plane (n points into the fluid)
    rel -= np.outer(s, n)
    r = np.linalg.norm(rel, axis=1)
    ring = (r > r_out) & (r < r_out + R)
    if r_in > 0:
        ring |= (r < r_in) & (r > r_in - R)
    sel = ring & (s < 0) & (s > -R)
    return np.ravel_multi_index(tuple(ijk[sel].T), shape)


def _inward(xb, nb_, dx, R):
    """Project buffer points across their patch to the fluid side (phase lookup)."""
    return xb + nb_ * (R + dx)
