"""Wall shell: the volume between the fluid surface and the surface shifted
outward, normal to the walls, by at least R (paper section 3; Dauch et al. 2017).

Construction (manifold3d, exact CSG on closed manifolds):

1. ``fluid_ext`` = fluid U one prism of depth R behind each *permeable* patch
   (the buffer zones, so the walls continue around them and the permeable patches
   themselves are not thickened);
2. the dilation of the wall patches by a ball of radius R is the union of the
   convex hulls of three balls centred on the vertices of each wall triangle
   (the Minkowski sum triangle + ball, exact up to the ball's tessellation; the
   ball radius is enlarged so that its inscribed polyhedron still contains the
   ball of radius R);
3. shell = (fluid_ext U dilation) - fluid_ext.

The shell's thickness is then checked: from sample points on every wall patch a
ray is cast along the outward normal and the distance to the shell's outer
surface is measured (>= R required); from permeable patches, the distance to any
wall material along the outward normal (0 shell thickness: none within R).

References
----------
Chaussonnet et al. (2020), section 3; Dauch et al. (2017), CAD2SPH;
manifold3d (https://github.com/elalish/manifold), Manifold.hull_points,
Manifold.batch_boolean.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .patches import PatchedMesh

SPHERE_SEGMENTS = 8


def _to_manifold(v, f):
    import manifold3d as mf
    m = mf.Manifold(mf.Mesh64(np.ascontiguousarray(v, np.float64), np.ascontiguousarray(f, np.uint64)))
    if m.status() != mf.Error.NoError:
        raise ValueError(f"mesh is not a closed oriented 2-manifold ({m.status()}); run `airblast repair` first")
    return m


def _from_manifold(m) -> tuple[np.ndarray, np.ndarray]:
    mesh = m.to_mesh64()
    return np.asarray(mesh.vert_properties)[:, :3].astype(np.float64), np.asarray(mesh.tri_verts).astype(np.int64)


def _boundary_edges(faces: np.ndarray) -> np.ndarray:
    """Directed edges used by exactly one face (the outline of a patch)."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    key = np.sort(e, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return e[cnt[inv.ravel()] == 1]


def patch_prism(mesh: PatchedMesh, group: int, depth: float, overlap: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed prism: the faces of one patch extruded along their outward normal
    from -overlap to +depth (into the buffer zone)."""
    f = mesh.faces[mesh.group == group]
    n = mesh.face_normals()[mesh.group == group]
    a = mesh.areas()[mesh.group == group]
    nrm = (n * a[:, None]).sum(0)
    nrm /= np.linalg.norm(nrm)
    used, local = np.unique(f, return_inverse=True)
    local = local.reshape(-1, 3)
    base = mesh.vertices[used] - overlap * nrm
    top = mesh.vertices[used] + depth * nrm
    nv = len(used)
    v = np.concatenate([base, top])
    bottom = local[:, ::-1]                 # base faces point into the fluid (outward of the prism)
    topf = local + nv
    be = _boundary_edges(local)
    sides = np.concatenate([np.column_stack([be[:, 0], be[:, 1], be[:, 1] + nv]),
                            np.column_stack([be[:, 0], be[:, 1] + nv, be[:, 0] + nv])])
    return v, np.concatenate([bottom, topf, sides])


@dataclass
class ShellReport:
    R: float
    volume_fluid: float
    volume_shell: float
    thickness_wall_min: float
    thickness_wall_p01: float
    thickness_wall_median: float
    n_samples_wall: int
    thickness_permeable_max: float
    n_samples_permeable: int
    passed: bool

    def as_dict(self):
        return dict(self.__dict__)


def build_shell(mesh: PatchedMesh, R: float, *, segments: int = SPHERE_SEGMENTS):
    """The wall shell and the extended fluid (fluid + buffer prisms) as
    (vertices, faces) pairs."""
    import manifold3d as mf
    fluid = _to_manifold(mesh.vertices, mesh.faces)
    ext = [fluid]
    for g in mesh.permeable_groups():
        if np.any(mesh.group == g):
            ext.append(_to_manifold(*patch_prism(mesh, g, R, 1e-3 * R)))
    fluid_ext = mf.Manifold.batch_boolean(ext, mf.OpType.Add)
    # ball whose inscribed polyhedron contains the ball of radius R
    r_ball = R / math.cos(math.pi / segments) ** 2
    ball = np.asarray(mf.Manifold.sphere(r_ball, segments).to_mesh64().vert_properties)[:, :3]
    walls = mesh.triangles[np.isin(mesh.group, mesh.wall_groups())]
    hulls = [mf.Manifold.hull_points((t[:, None, :] + ball[None]).reshape(-1, 3)) for t in walls]
    dil = mf.Manifold.batch_boolean(hulls + [fluid_ext], mf.OpType.Add)
    shell = dil - fluid_ext
    return _from_manifold(shell), _from_manifold(fluid_ext), _from_manifold(dil)


def check_shell(mesh: PatchedMesh, shell_tri: np.ndarray, dil_tri: np.ndarray, R: float,
                n_samples: int = 2000, seed: int = 0) -> ShellReport:
    """Measured shell thickness along the outward normal of the fluid surface."""
    from .inside import first_hit
    rng = np.random.default_rng(seed)
    tri, nrm, area = mesh.triangles, mesh.face_normals(), mesh.areas()

    def sample(sel, k):
        idx = np.flatnonzero(sel)
        if len(idx) == 0:
            return np.empty((0, 3)), np.empty((0, 3))
        pick = rng.choice(idx, size=k, p=area[idx] / area[idx].sum())
        u, v = rng.random(k), rng.random(k)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        t = tri[pick]
        return t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0]), nrm[pick]

    wall = np.isin(mesh.group, mesh.wall_groups())
    pw, nw = sample(wall, n_samples)
    eps = 1e-6 * R
    # distance from the fluid wall to the outer surface of fluid U shell (the
    # dilation): a ray through a thin wall between two ducts crosses the wall and
    # the neighbouring duct, both of which give the fluid particles support
    tw = first_hit(dil_tri, pw + eps * nw, nw) + eps
    pp, npm = sample(~wall, max(200, n_samples // 4))
    tp = first_hit(shell_tri, pp + eps * npm, npm) if len(pp) else np.empty(0)
    # on a permeable patch the first shell face along the normal must be the side of
    # the buffer zone (or nothing): shell thickness 0 means no wall material at the patch
    from .inside import contains
    in_shell = contains(shell_tri, pp + 0.5 * R * npm) if len(pp) else np.zeros(0, bool)
    thick_p = float(np.max(np.where(in_shell, tp, 0.0))) if len(pp) else 0.0
    vs = _signed_volume(shell_tri)
    return ShellReport(R, mesh.volume(), vs, float(tw.min()), float(np.quantile(tw, 0.01)),
                       float(np.median(tw)), len(tw), thick_p, len(pp),
                       bool(tw.min() >= R * (1 - 1e-6) and thick_p == 0.0))


def _signed_volume(t):
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)
