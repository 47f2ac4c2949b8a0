"""Parametric airblast nozzle with gmsh's OpenCASCADE kernel (paper section 4).

The fluid volume is the revolution about the z axis of one closed profile in the
(r, z) half-plane: four ducts (stage 1 around the swirl splitter, liquid, stage 2
with the lip curved towards the axis, entrainment annulus) that open into the
cylindrical cavity. Each profile edge carries a patch name; after revolving, each
surface is classified by the edge it came from and put in a gmsh physical group.
Outputs: STEP (geometry), ``.msh`` (with physical groups), a patch-tagged STL
(:mod:`pipeline.geometry.patches`) and the liquid-duct region STL.

References
----------
Chaussonnet et al. (2020), section 4, Table 1, Figs 5-6 (dimensions);
section 3 and Dauch et al. (2017) for the CAD -> STL -> particles workflow.
gmsh OCC API: https://gmsh.info/doc/texinfo/gmsh.html (occ.revolve, physical groups).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .schema import NOZZLE_PATCHES, Nozzle

N_SPLINE = 17  # interpolation points of each curved profile edge


@dataclass
class Edge:
    """One profile edge in the (r, z) half-plane: a polyline through ``pts`` that
    gmsh turns into a line (2 points) or an interpolating spline."""

    pts: np.ndarray  # (k, 2) r, z
    patch: str | None  # None: on the axis (revolves to nothing)


@dataclass
class Profile:
    edges: list[Edge]
    liquid: list[Edge] = field(default_factory=list)  # closed profile of the liquid duct region

    def polygon(self, edges=None) -> np.ndarray:
        """The closed profile as one (k, 2) polyline (densely sampled splines)."""
        edges = self.edges if edges is None else edges
        return np.concatenate([e.pts[:-1] for e in edges])


def _boundaries(nz: Nozzle):
    """r(z) of each radial boundary for z in [-L, 0]: list of (edges as callables)."""
    L, Li, Lc, Le = nz.nozzle_length, nz.inlet_length, nz.converge_length, nz.exit_length
    t = nz.wall_thickness
    alpha = math.asin(Le / nz.lip_radius)               # lip exit angle towards the axis
    lip_sag = nz.lip_radius * (1.0 - math.cos(alpha))    # lip radius drop over the exit section
    z0, z1, z2 = -L, -L + Li, -Le                        # inlet, start of convergence, start of exit

    def duct(r_in, r_ex, lip=False):
        r_c = r_ex + (lip_sag if lip else 0.0)          # radius at the end of the converging part

        def conv(z):
            s = (z - z1) / Lc
            return r_in + (r_c - r_in) * 0.5 * (1.0 - np.cos(np.pi * s))

        def exit_(z):
            if not lip:
                return np.full_like(z, r_ex)
            # circular arc of radius lip_radius, axial at z = -Le, angle alpha at z = 0
            # centre (r_ex - R cos(alpha), -Le): r = r_ex - R cos(alpha) + R cos(asin((z + Le) / R))
            R = nz.lip_radius
            return r_ex - R * math.cos(alpha) + R * np.cos(np.arcsin(np.clip((z + Le) / R, -1, 1)))
        return conv, exit_, r_in

    b = {
        "s1o": duct(nz.stage1_r_out, nz.stage1_exit_r_out),
        "lqi": duct(nz.liquid_r_in, nz.liquid_exit_r_in),
        "lqo": duct(nz.liquid_r_out, nz.liquid_exit_r_out),
        "s2i": duct(nz.stage2_r_in, nz.stage2_exit_r_in),
        "s2o": duct(nz.stage2_r_out, nz.stage2_exit_r_out, lip=True),
        "noz": duct(nz.entrainment_r_in, nz.stage2_exit_r_out + t, lip=True),
    }
    return b, (z0, z1, z2)


def _wall_edges(bnd, zs, downstream: bool, patch="wall_nozzle") -> list[Edge]:
    """The three edges of one radial boundary (straight, converging, exit), in the
    direction of increasing z (downstream) or reversed."""
    conv, exit_, r_in = bnd
    z0, z1, z2 = zs
    zc = np.linspace(z1, z2, N_SPLINE)
    ze = np.linspace(z2, 0.0, N_SPLINE)
    ex = exit_(ze)
    edges = [Edge(np.array([[r_in, z0], [r_in, z1]]), patch),
             Edge(np.column_stack([conv(zc), zc]), patch),
             Edge(np.column_stack([ex, ze]) if np.ptp(ex) > 0 else np.array([[ex[0], z2], [ex[0], 0.0]]), patch)]
    if downstream:
        return edges
    return [Edge(e.pts[::-1].copy(), e.patch) for e in edges[::-1]]


def nozzle_profile(nz: Nozzle) -> Profile:
    """The closed (r, z) profile of the fluid volume, counter-clockwise, with patches."""
    b, zs = _boundaries(nz)
    z0 = zs[0]
    Lc, Rc = nz.cavity_length, nz.cavity_diameter / 2
    zse = z0 + nz.splitter_length
    seg = lambda a, c, patch: Edge(np.array([a, c], float), patch)
    e: list[Edge] = []
    e.append(seg((0.0, zse), (0.0, Lc), None))                           # axis
    e.append(seg((0.0, Lc), (Rc, Lc), "outlet"))
    e.append(seg((Rc, Lc), (Rc, z0), "wall_cavity"))
    e.append(seg((Rc, z0), (nz.entrainment_r_in, z0), "inlet_entrainment"))
    e += _wall_edges(b["noz"], zs, True)
    e.append(seg((nz.stage2_exit_r_out + nz.wall_thickness, 0.0), (nz.stage2_exit_r_out, 0.0), "wall_nozzle"))
    e += _wall_edges(b["s2o"], zs, False)
    e.append(seg((nz.stage2_r_out, z0), (nz.stage2_r_in, z0), "inlet_stage2"))
    e += _wall_edges(b["s2i"], zs, True)
    e.append(seg((nz.stage2_exit_r_in, 0.0), (nz.liquid_exit_r_out, 0.0), "wall_nozzle"))
    e += _wall_edges(b["lqo"], zs, False)
    e.append(seg((nz.liquid_r_out, z0), (nz.liquid_r_in, z0), "inlet_liquid"))
    e += _wall_edges(b["lqi"], zs, True)
    e.append(seg((nz.liquid_exit_r_in, 0.0), (nz.stage1_exit_r_out, 0.0), "wall_nozzle"))
    e += _wall_edges(b["s1o"], zs, False)
    e.append(seg((nz.stage1_r_out, z0), (nz.stage1_r_in, z0), "inlet_stage1"))
    e.append(seg((nz.stage1_r_in, z0), (nz.stage1_r_in, zse), "wall_nozzle"))  # splitter side
    e.append(seg((nz.stage1_r_in, zse), (0.0, zse), "wall_nozzle"))            # splitter end
    liq = [seg((nz.liquid_r_out, z0), (nz.liquid_r_in, z0), "inlet_liquid")]
    liq += _wall_edges(b["lqi"], zs, True)
    ze = nz.liquid_extension  # the initial liquid sheet beyond the exit, if any
    if ze > 0:
        liq.append(seg((nz.liquid_exit_r_in, 0.0), (nz.liquid_exit_r_in, ze), None))
        liq.append(seg((nz.liquid_exit_r_in, ze), (nz.liquid_exit_r_out, ze), None))
        liq.append(seg((nz.liquid_exit_r_out, ze), (nz.liquid_exit_r_out, 0.0), None))
    else:
        liq.append(seg((nz.liquid_exit_r_in, 0.0), (nz.liquid_exit_r_out, 0.0), None))
    liq += _wall_edges(b["lqo"], zs, False)
    return Profile(e, liq)


def polygon_area_volume(poly: np.ndarray) -> tuple[float, float]:
    """Area of an (r, z) polygon and the volume of its revolution (Pappus)."""
    r, z = poly[:, 0], poly[:, 1]
    r2, z2 = np.roll(r, -1), np.roll(z, -1)
    cross = r * z2 - r2 * z
    area = 0.5 * cross.sum()
    # Pappus: V = 2 pi * integral r dA = 2 pi * sum (r + r2) cross / 6
    vol = 2 * np.pi * ((r + r2) * cross).sum() / 6.0
    return abs(area), abs(vol)


def _gmsh_init():
    import gmsh
    if gmsh.isInitialized():
        gmsh.finalize()
    gmsh.initialize(readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.Verbosity", 1)
    return gmsh


def _occ_revolve(gmsh, edges: list[Edge]) -> tuple[int, list[tuple[int, str | None]]]:
    """Build the profile face in the y = 0 plane (x = r), revolve it 2 pi about z;
    returns the volume tag and (surface tag, patch) for every surface."""
    occ = gmsh.model.occ
    pt_cache: dict[tuple, int] = {}

    def point(r, z):
        key = (round(r, 12), round(z, 12))
        if key not in pt_cache:
            pt_cache[key] = occ.addPoint(r, 0.0, z)
        return pt_cache[key]

    curves = []
    for e in edges:
        tags = [point(*p) for p in e.pts]
        curves.append(occ.addLine(*tags) if len(tags) == 2 else occ.addSpline(tags))
    loop = occ.addCurveLoop(curves)
    face = occ.addPlaneSurface([loop])
    out = occ.revolve([(2, face)], 0, 0, 0, 0, 0, 1, 2 * math.pi)
    occ.synchronize()
    vols = [t for d, t in out if d == 3]
    if len(vols) != 1:
        raise RuntimeError(f"revolving the nozzle profile gave {len(vols)} volumes")
    vol = vols[0]
    surfs = [s for _, s in gmsh.model.getBoundary([(3, vol)], oriented=False)]
    return vol, surfs


def _classify(edges: list[Edge], xyz, tri, owner) -> dict[int, str]:
    """Patch of each surface: the majority over its triangles of the profile edge
    nearest (in the (r, z) half-plane) to the triangle's centroid."""
    c = xyz[tri].mean(axis=1)
    rz = np.column_stack([np.hypot(c[:, 0], c[:, 1]), c[:, 2]])
    named = [e for e in edges if e.patch is not None]
    dist = np.stack([_dist_to_polyline_many(rz, e.pts) for e in named], axis=1)
    best = dist.argmin(axis=1)
    out = {}
    for s in np.unique(owner):
        votes = np.bincount(best[owner == s], minlength=len(named))
        out[int(s)] = named[int(votes.argmax())].patch
    return out


def _dist_to_polyline_many(p, pts):
    a, b = pts[:-1], pts[1:]
    ab = b - a
    d = np.full(len(p), np.inf)
    for k in range(len(a)):
        t = np.clip(((p - a[k]) @ ab[k]) / max(ab[k] @ ab[k], 1e-300), 0, 1)
        d = np.minimum(d, np.linalg.norm(a[k] + t[:, None] * ab[k] - p, axis=1))
    return d


def _mesh_surfaces(gmsh, size_max: float, curvature: int, size_min: float):
    opt = gmsh.option.setNumber
    opt("Mesh.MeshSizeMax", size_max)
    opt("Mesh.MeshSizeMin", size_min)
    opt("Mesh.MeshSizeFromCurvature", curvature)
    opt("Mesh.MeshSizeExtendFromBoundary", 1)
    opt("Mesh.Algorithm", 6)
    gmsh.model.mesh.generate(2)


def _surface_triangles(gmsh, surfs):
    """Node coordinates (n, 3), triangles (m, 3) and the surface tag of each triangle."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = np.full(int(tags.max()) + 1, -1, np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    xyz = coords.reshape(-1, 3)
    tris, owner = [], []
    for s in surfs:
        types, _, nodes = gmsh.model.mesh.getElements(2, s)
        for t, n in zip(types, nodes):
            if t != 2:
                raise RuntimeError(f"surface {s}: unexpected element type {t}")
            f = index[n.astype(np.int64)].reshape(-1, 3)
            tris.append(f)
            owner.append(np.full(len(f), s))
    return xyz, np.concatenate(tris), np.concatenate(owner)


@dataclass
class CadResult:
    volume_cad: float           # OCC volume of the fluid [m^3]
    volume_pappus: float        # volume of the polygonal profile's revolution [m^3]
    volume_liquid_cad: float
    patches: dict               # name -> {"group", "role", "surfaces", "area"}
    n_triangles: int
    files: dict


def build_nozzle(nz: Nozzle, out_dir: str | Path, *, mesh_size: float = 1.0e-3,
                 mesh_curvature: int = 20) -> CadResult:
    """Build the nozzle in gmsh OCC and write, into ``out_dir``, ``fluid.step``,
    ``fluid.msh`` (physical groups = patches), ``fluid.stl`` + ``fluid.patches.json``
    (per-face patch tags) and ``liquid.stl`` (the liquid-duct region)."""
    from solver.io import atomic_path

    from .patches import PatchedMesh, write_patched_stl
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    prof = nozzle_profile(nz)
    names = list(NOZZLE_PATCHES)
    gmsh = _gmsh_init()
    try:
        gmsh.model.add("nozzle")
        vol, surf_tags = _occ_revolve(gmsh, prof.edges)
        v_cad = gmsh.model.occ.getMass(3, vol)
        with atomic_path(out / "fluid.step") as tmp:
            gmsh.write(str(tmp.with_suffix(".step")))
            tmp.with_suffix(".step").replace(tmp)
        _mesh_surfaces(gmsh, mesh_size, mesh_curvature, min(mesh_size, nz.wall_thickness) / 2)
        xyz, tri, owner = _surface_triangles(gmsh, surf_tags)
        patch_of = _classify(prof.edges, xyz, tri, owner)
        patches = {}
        for name in names:
            ss = [s for s in surf_tags if patch_of[s] == name]
            if not ss:
                raise RuntimeError(f"patch {name} has no surface")
            g = names.index(name) + 1
            gmsh.model.addPhysicalGroup(2, ss, tag=g, name=name)
            patches[name] = {"group": g, "role": NOZZLE_PATCHES[name], "surfaces": ss,
                             "area": float(sum(gmsh.model.occ.getMass(2, s) for s in ss))}
        gmsh.model.addPhysicalGroup(3, [vol], tag=100, name="fluid")
        groups = np.array([names.index(patch_of[s]) + 1 for s in owner], np.int32)
        with atomic_path(out / "fluid.msh") as tmp:
            gmsh.write(str(tmp.with_suffix(".msh")))
            tmp.with_suffix(".msh").replace(tmp)
        # liquid duct region (phase assignment)
        gmsh.model.add("liquid")
        lvol, lsurfs = _occ_revolve(gmsh, prof.liquid)
        v_liq = gmsh.model.occ.getMass(3, lvol)
        _mesh_surfaces(gmsh, mesh_size, mesh_curvature, min(mesh_size, nz.wall_thickness) / 2)
        lxyz, ltri, _ = _surface_triangles(gmsh, lsurfs)
    finally:
        gmsh.finalize()
    roles = {n: NOZZLE_PATCHES[n] for n in names}
    pm = PatchedMesh.from_arrays(xyz, tri, groups, names, roles).oriented()
    write_patched_stl(out / "fluid.stl", pm, unit="m")
    liq = PatchedMesh.from_arrays(lxyz, ltri, np.ones(len(ltri), np.int32), ["liquid"], {"liquid": "wall_noslip"}).oriented()
    write_patched_stl(out / "liquid.stl", liq, unit="m")
    _, v_pap = polygon_area_volume(prof.polygon())
    return CadResult(float(v_cad), float(v_pap), float(v_liq), patches, len(pm.faces),
                     {k: str(out / k) for k in ("fluid.step", "fluid.msh", "fluid.stl", "fluid.patches.json", "liquid.stl")})
