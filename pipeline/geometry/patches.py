"""Patch-tagged surface meshes: a closed triangle mesh whose faces each carry a
boundary-patch id (``group``), with the patch names and roles beside it.

On disk: a binary STL whose per-facet 16-bit "attribute byte count" holds the
group id (1-based; 0 = untagged), and a sidecar ``<name>.patches.json``
(``{"unit", "patches": [{"group", "name", "role"}]}``). Any STL reader opens the
file (the attribute field is ignored by most); ours gets the tags back.

References
----------
Binary STL layout: 80-byte header, uint32 count, per facet 12 float32 + uint16
attribute (https://en.wikipedia.org/wiki/STL_(file_format)#Binary).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .schema import PERMEABLE

STL_DTYPE = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
UNIT_FACTOR = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "in": 0.0254}


@dataclass
class PatchedMesh:
    vertices: np.ndarray          # (n, 3) float64 [m]
    faces: np.ndarray             # (m, 3) int64
    group: np.ndarray             # (m,) int32, 1-based patch id (0 = none)
    names: list[str]              # names[g - 1] is the patch of group g
    roles: dict[str, str] = field(default_factory=dict)

    @classmethod
    def from_arrays(cls, v, f, g, names, roles):
        return cls(np.asarray(v, np.float64), np.asarray(f, np.int64), np.asarray(g, np.int32),
                   list(names), dict(roles))

    # --- geometry helpers -------------------------------------------------
    @property
    def triangles(self) -> np.ndarray:
        return self.vertices[self.faces]

    def face_normals(self) -> np.ndarray:
        t = self.triangles
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)

    def areas(self) -> np.ndarray:
        t = self.triangles
        return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)

    def volume(self) -> float:
        """Signed enclosed volume (divergence theorem); > 0 for outward normals."""
        t = self.triangles
        return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)

    def group_of(self, name: str) -> int:
        return self.names.index(name) + 1

    def role_of_group(self, g: int) -> str:
        return self.roles[self.names[g - 1]]

    def wall_groups(self) -> list[int]:
        return [i + 1 for i, n in enumerate(self.names) if self.roles.get(n) not in PERMEABLE]

    def permeable_groups(self) -> list[int]:
        return [i + 1 for i, n in enumerate(self.names) if self.roles.get(n) in PERMEABLE]

    def patch_plane(self, g: int) -> dict:
        """Plane of a planar patch: area-weighted centroid, inward unit normal (into the
        fluid), area, and about the centroid the radii of its boundary loops: r_out the
        largest, r_in the smallest where the boundary has an inner loop (an annulus),
        else 0 (a disc)."""
        sel = self.group == g
        tri, a = self.triangles[sel], self.areas()[sel]
        n = (self.face_normals()[sel] * a[:, None]).sum(0)
        n /= np.linalg.norm(n)
        centre = (tri.mean(1) * a[:, None]).sum(0) / a.sum()
        f = self.faces[sel]
        e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        edges, count = np.unique(e, axis=0, return_counts=True)
        rel = self.vertices[np.unique(edges[count == 1])] - centre  # boundary-loop vertices
        rel -= np.outer(rel @ n, n)
        r = np.linalg.norm(rel, axis=1)
        return {"normal": (-n).tolist(), "centre": centre.tolist(), "area": float(a.sum()),
                "r_in": float(r.min()) if r.min() < 0.99 * r.max() else 0.0, "r_out": float(r.max())}

    def submesh(self, groups) -> "PatchedMesh":
        keep = np.isin(self.group, list(groups))
        return PatchedMesh(self.vertices, self.faces[keep], self.group[keep], self.names, self.roles)

    def to_trimesh(self, process=False):
        import trimesh
        return trimesh.Trimesh(self.vertices, self.faces, process=process)

    def scaled(self, factor: float) -> "PatchedMesh":
        return PatchedMesh(self.vertices * factor, self.faces, self.group, self.names, self.roles)

    def oriented(self) -> "PatchedMesh":
        """Merge coincident vertices and orient every face consistently outward
        (trimesh.repair.fix_normals); face order and tags are kept."""
        import trimesh
        m = trimesh.Trimesh(self.vertices, self.faces, process=False)
        m.merge_vertices(merge_tex=True, merge_norm=True)
        trimesh.repair.fix_normals(m, multibody=True)
        return PatchedMesh(np.asarray(m.vertices), np.asarray(m.faces), self.group, self.names, self.roles)


def sidecar_path(stl_path) -> Path:
    p = Path(stl_path)
    return p.with_name(p.stem + ".patches.json")


def write_patched_stl(path, mesh: PatchedMesh, unit: str = "m") -> None:
    """Binary STL (group id in the attribute field) + the ``.patches.json`` sidecar,
    both written atomically. Coordinates are written in ``unit``."""
    from solver.io import atomic_path, write_json_atomic
    f = 1.0 / UNIT_FACTOR[unit]
    rec = np.zeros(len(mesh.faces), STL_DTYPE)
    rec["v"] = mesh.triangles * f
    rec["n"] = mesh.face_normals()
    rec["attr"] = mesh.group.astype(np.uint16)
    header = b"airblast patch-tagged STL: attribute = patch group id".ljust(80, b" ")
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(header)
            fh.write(np.uint32(len(rec)).tobytes())
            fh.write(rec.tobytes())
    write_json_atomic(sidecar_path(path), {
        "unit": unit, "patches": [{"group": i + 1, "name": n, "role": mesh.roles.get(n, "wall_noslip")}
                                  for i, n in enumerate(mesh.names)]})


def read_stl_soup(path) -> tuple[np.ndarray, np.ndarray]:
    """Triangles (m, 3, 3) and attribute words (m,) of a binary or ASCII STL."""
    data = Path(path).read_bytes()
    if len(data) >= 84:
        n = int(np.frombuffer(data[80:84], "<u4")[0])
        if 84 + n * 50 == len(data):
            rec = np.frombuffer(data[84:], STL_DTYPE, count=n)
            return rec["v"].astype(np.float64), rec["attr"].astype(np.int32)
    text = data.decode("ascii", errors="replace")
    if not text.lstrip().startswith("solid"):
        raise ValueError(f"{path}: neither a binary nor an ASCII STL")
    vals = [line.split()[1:4] for line in text.splitlines() if line.strip().startswith("vertex")]
    v = np.array(vals, np.float64).reshape(-1, 3, 3)
    return v, np.zeros(len(v), np.int32)


def soup_to_mesh(tris: np.ndarray, decimals: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Index a triangle soup by exact (or rounded) vertex coordinates."""
    flat = tris.reshape(-1, 3)
    key = flat if decimals is None else np.round(flat, decimals)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    return flat[np.unique(inv, return_index=True)[1]] if decimals is None else uniq, inv.reshape(-1, 3)


def read_patched_stl(path) -> PatchedMesh:
    """Read a patch-tagged STL and its sidecar (if any); coordinates converted to m."""
    tris, attr = read_stl_soup(path)
    side = sidecar_path(path)
    if side.exists():
        meta = json.loads(side.read_text())
        unit = meta.get("unit", "m")
        pats = sorted(meta["patches"], key=lambda p: p["group"])
        names = [p["name"] for p in pats]
        roles = {p["name"]: p["role"] for p in pats}
    else:
        unit, names, roles = "m", ["wall"], {"wall": "wall_noslip"}
        attr = np.ones_like(attr)
    v, f = soup_to_mesh(tris)
    return PatchedMesh(v * UNIT_FACTOR[unit], f, attr, names, roles)


def assign_patches(mesh: PatchedMesh, patch_defs, base_dir: Path | None = None) -> PatchedMesh:
    """Tag the faces of a user mesh from the scene's patch definitions
    (:class:`pipeline.geometry.schema.PatchDef`): first match wins; a definition
    with no selector takes every face not matched otherwise."""
    t = mesh.triangles
    cen = t.mean(axis=1)
    group = np.zeros(len(t), np.int32)
    names = [p.name for p in patch_defs]
    default = None
    for gi, p in enumerate(patch_defs, start=1):
        free = group == 0
        if p.plane is not None:
            n = np.asarray(p.plane.normal, float)
            n /= np.linalg.norm(n)
            d = np.abs((t - np.asarray(p.plane.point)) @ n).max(axis=1)
            sel = d <= p.plane.tolerance
        elif p.box is not None:
            sel = np.all((cen >= np.asarray(p.box.lo)) & (cen <= np.asarray(p.box.hi)), axis=1)
        elif p.file is not None:
            ptris, _ = read_stl_soup(Path(base_dir or ".") / p.file)
            pc = ptris.mean(axis=1) * (np.linalg.norm(mesh.vertices, axis=1).max() /
                                        max(np.linalg.norm(ptris.reshape(-1, 3), axis=1).max(), 1e-300))
            from scipy.spatial import cKDTree
            dist, _ = cKDTree(pc).query(cen)
            sel = dist <= 1e-6 * max(np.ptp(mesh.vertices, axis=0).max(), 1e-300)
        else:
            default = gi
            continue
        group[free & sel] = gi
    if default is not None:
        group[group == 0] = default
    if np.any(group == 0):
        c = cen[group == 0][0]
        raise ValueError(f"{int((group == 0).sum())} faces match no patch definition (e.g. the face at "
                         f"{c.tolist()} m); add a patch without selector as the default")
    return PatchedMesh(mesh.vertices, mesh.faces, group, names, {p.name: p.role for p in patch_defs})
