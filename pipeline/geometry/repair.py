"""STL check and repair (trimesh): merge duplicate vertices, remove degenerate and
duplicate faces, fix winding and normals, fill small holes; refuse what cannot
be made a closed 2-manifold, saying where; and a unit plausibility check against
dx (a millimetre mesh declared as metres is caught).

Per-face patch tags travel through every step (faces are only removed or
appended; filled holes take the tag of the neighbouring face).

References
----------
trimesh.repair (fix_winding, fix_inversion, fill_holes), trimesh.Trimesh
(merge_vertices, nondegenerate_faces, unique_faces): https://trimesh.org;
Chaussonnet et al. (2020), section 3 (MeshLab check/repair in their workflow).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .patches import PatchedMesh


class RepairError(ValueError):
    """A mesh that cannot be repaired; the message says where."""


@dataclass
class RepairReport:
    n_faces_in: int
    n_faces_out: int
    merged_vertices: int = 0
    degenerate_faces: int = 0
    duplicate_faces: int = 0
    flipped_faces: int = 0
    inverted: bool = False
    holes_filled: int = 0
    hole_faces_added: int = 0
    watertight: bool = False
    volume: float = 0.0
    extent: list = field(default_factory=list)
    notes: list = field(default_factory=list)

    def as_dict(self):
        return dict(self.__dict__)


def _edge_use(faces):
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    uniq, cnt = np.unique(e, axis=0, return_counts=True)
    return uniq, cnt


def _loops(edges: np.ndarray) -> list[np.ndarray]:
    """Connected components of an edge set (vertex index arrays)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    v = np.unique(edges)
    idx = {int(a): i for i, a in enumerate(v)}
    a = np.array([idx[int(x)] for x in edges[:, 0]])
    b = np.array([idx[int(x)] for x in edges[:, 1]])
    g = coo_matrix((np.ones(len(a)), (a, b)), shape=(len(v), len(v)))
    n, lab = connected_components(g, directed=False)
    return [v[lab == k] for k in range(n)]


def _where(vertices, loop_vertices) -> str:
    p = vertices[loop_vertices]
    c = p.mean(axis=0)
    size = float(np.ptp(p, axis=0).max())
    return f"centre ({c[0]:.6g}, {c[1]:.6g}, {c[2]:.6g}) m, size {size:.3g} m, {len(p)} vertices"


def check_units(mesh: PatchedMesh, dx: float, *, min_cells: float = 10.0, max_cells: float = 1e4) -> None:
    """Plausibility of the declared unit: the mesh must span at least ``min_cells``
    and at most ``max_cells`` particle spacings along its largest extent."""
    ext = float(np.ptp(mesh.vertices, axis=0).max())
    cells = ext / dx
    if cells < min_cells or cells > max_cells:
        hint = ""
        for name, f in (("mm", 1e-3), ("um", 1e-6), ("m", 1e3)):
            if min_cells <= cells * f <= max_cells:
                hint = f"; if the file is in {name}, declare unit: {name}"
                break
        raise RepairError(f"implausible size: the mesh spans {ext:.6g} m = {cells:.3g} particle spacings "
                          f"(dx = {dx:.3g} m); expected {min_cells:g} to {max_cells:g}{hint}")


def repair(mesh: PatchedMesh, *, dx: float | None = None, max_hole: float | None = None,
           merge_tol: float | None = None) -> tuple[PatchedMesh, RepairReport]:
    """Repair ``mesh`` (coordinates in m). Holes whose outline spans at most
    ``max_hole`` (default: 2 dx or 1.5 x the longest edge, whichever is larger) are filled; larger ones and
    non-manifold edges are refused with their location."""
    import trimesh
    rep = RepairReport(n_faces_in=len(mesh.faces), n_faces_out=0)
    if dx is not None:
        check_units(mesh, dx)
    ext = float(np.ptp(mesh.vertices, axis=0).max())
    tol = merge_tol if merge_tol is not None else 1e-9 * ext
    if max_hole is None:  # a few missing faces: 2 dx or 1.5 x the longest edge
        t0 = mesh.triangles
        longest = float(np.linalg.norm(t0 - np.roll(t0, 1, axis=1), axis=2).max()) if len(t0) else 0.0
        max_hole = max(2 * dx if dx else 0.0, 1.5 * longest)
    # 1. merge duplicate vertices (within tol)
    key = np.round(mesh.vertices / tol).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.ravel()
    rep.merged_vertices = int(len(mesh.vertices) - len(first))
    v = mesh.vertices[first]
    f = inv[mesh.faces]
    g = mesh.group.copy()
    # 2. degenerate faces (repeated index or zero area) and duplicates
    t = v[f]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    bad = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]) | (area <= (tol * tol))
    rep.degenerate_faces = int(bad.sum())
    f, g = f[~bad], g[~bad]
    _, ui = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    ui = np.sort(ui)
    rep.duplicate_faces = int(len(f) - len(ui))
    f, g = f[ui], g[ui]
    # 3. non-manifold edges: refuse
    edges, cnt = _edge_use(f)
    nm = edges[cnt > 2]
    if len(nm):
        loops = _loops(nm)
        raise RepairError(f"{len(nm)} non-manifold edges (shared by more than two faces), e.g. at "
                          f"{_where(v, loops[0])}; split or clean the geometry at its source")
    # 4. holes: fill small boundary loops, refuse large ones
    open_e = edges[cnt == 1]
    if len(open_e):
        m = trimesh.Trimesh(v, f, process=False)
        for loop in _loops(open_e):
            size = float(np.ptp(v[loop], axis=0).max())
            if size > max_hole:
                raise RepairError(f"the mesh is not closed: a boundary loop (hole) of {_where(v, loop)} "
                                  f"is larger than the fillable {max_hole:.3g} m; close it in the CAD")
        n0 = len(m.faces)
        trimesh.repair.fill_holes(m)
        added = len(m.faces) - n0
        if not m.is_watertight:
            loops = _loops(_edge_use(np.asarray(m.faces))[0][_edge_use(np.asarray(m.faces))[1] == 1])
            raise RepairError(f"holes could not be filled, e.g. the boundary loop at {_where(v, loops[0])}")
        rep.holes_filled = len(_loops(open_e))
        rep.hole_faces_added = int(added)
        v, f_new = np.asarray(m.vertices), np.asarray(m.faces)
        # new faces take the tag of the nearest old face (by centroid)
        from scipy.spatial import cKDTree
        old_c = v[f].mean(axis=1)
        _, near = cKDTree(old_c).query(v[f_new[len(f):]].mean(axis=1))
        g = np.concatenate([g, g[near]])
        f = f_new
    # 5. winding and orientation
    m = trimesh.Trimesh(v, f, process=False)
    before = m.faces.copy()
    trimesh.repair.fix_winding(m)
    rep.flipped_faces = int(np.any(np.asarray(m.faces) != before, axis=1).sum())
    if m.volume < 0:
        m.invert()
        rep.inverted = True
    f = np.asarray(m.faces)
    out = PatchedMesh(v, f, g.astype(np.int32), mesh.names, mesh.roles)
    rep.watertight = bool(m.is_watertight and m.is_winding_consistent)
    if not rep.watertight:
        raise RepairError("the mesh is not watertight after repair (inconsistent winding)")
    rep.volume = out.volume()
    rep.extent = np.ptp(v, axis=0).tolist()
    rep.n_faces_out = len(f)
    if rep.flipped_faces and rep.flipped_faces > 0.5 * len(f):
        rep.notes.append("more than half of the faces were flipped: check the source's orientation")
    return out, rep
