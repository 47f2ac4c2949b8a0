"""The preprocessing stages as library functions from files to files (called by
``pipeline/stages/{geometry,repair,offset,lattice,pack,settle}_cmd.py`` and the tests).

geometry : scene -> DIR/fluid.step, fluid.msh, fluid.stl (+ .patches.json), liquid.stl, geometry.json, geometry.png
repair   : STL -> repaired STL (+ sidecar), repair.json
offset   : STL -> shell.stl, fluid_ext.stl, dilated.stl, offset.json, offset.png
lattice  : fluid STL + shell STL -> particles.h5 (snapshot layout), lattice.json, lattice.png
pack     : particles.h5 + STLs -> packed.h5, pack.json, pack.png
settle   : packed.h5 -> settled.h5, settled.json, settled.png (damped run of the solver)
Every file is written atomically (``solver.io``); each JSON is the stage's report
and manifest (inputs, outputs with sha256, timings).
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

import numpy as np

from solver.io import read_snapshot, write_json_atomic, write_snapshot
from solver.particles import Kind, match_by_id

from .patches import PatchedMesh, read_patched_stl, write_patched_stl


def _sha(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _manifest(inputs, outputs, t0, **report):
    return {"inputs": [str(p) for p in inputs],
            "outputs": {str(p): _sha(p) for p in outputs if Path(p).exists()},
            "wall_s": round(time.perf_counter() - t0, 3), **report}


def _R(scene) -> float:
    g = scene.geometry
    layers = g.wall_layers if g is not None else 3.0
    return layers * scene.h


def _tri_file(path) -> np.ndarray:
    return read_patched_stl(path).triangles


def geometry_stage(scene, out_dir, scene_dir=None) -> dict:
    """Parametric nozzle (or user file: convert + tag) -> patch-tagged STL etc."""
    from .preview import mesh_png
    from .schema import Geometry
    t0 = time.perf_counter()
    out = Path(out_dir)
    g = scene.geometry or Geometry()
    if g.source == "nozzle":
        from .cad import build_nozzle
        res = build_nozzle(g.nozzle, out, mesh_size=g.mesh_size, mesh_curvature=g.mesh_curvature)
        mesh = read_patched_stl(out / "fluid.stl")
        report = {"source": "nozzle", "volume_cad": res.volume_cad, "volume_profile": res.volume_pappus,
                  "volume_stl": mesh.volume(), "volume_liquid_cad": res.volume_liquid_cad,
                  "n_triangles": res.n_triangles, "patches": res.patches,
                  "nozzle": g.nozzle.model_dump()}
    else:
        mesh, report = _user_geometry(g, out, Path(scene_dir or "."), scene.dx)
    mesh_png(out / "geometry.png", mesh, title=f"{scene.name}: fluid surface patches (y = 0)")
    files = [out / n for n in ("fluid.step", "fluid.msh", "fluid.stl", "fluid.patches.json", "liquid.stl", "geometry.png")]
    man = _manifest([], files, t0, **report)
    write_json_atomic(out / "geometry.json", man)
    return man


def _user_geometry(g, out: Path, base: Path, dx: float):
    from .patches import UNIT_FACTOR, assign_patches, read_stl_soup, soup_to_mesh
    src = base / g.file.path
    f = UNIT_FACTOR[g.file.unit]
    if src.suffix.lower() in (".step", ".stp"):
        from .cad import _gmsh_init
        gmsh = _gmsh_init()
        try:
            gmsh.model.occ.importShapes(str(src))
            gmsh.model.occ.synchronize()
            gmsh.option.setNumber("Mesh.MeshSizeMax", g.mesh_size / f)
            gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", g.mesh_curvature)
            gmsh.model.mesh.generate(2)
            tags, coords, _ = gmsh.model.mesh.getNodes()
            index = np.full(int(tags.max()) + 1, -1, np.int64)
            index[tags.astype(np.int64)] = np.arange(len(tags))
            _, _, nodes = gmsh.model.mesh.getElements(2)
            tri = coords.reshape(-1, 3)[index[np.concatenate(nodes).astype(np.int64)].reshape(-1, 3)]
        finally:
            gmsh.finalize()
    else:
        tri, _ = read_stl_soup(src)
    v, fc = soup_to_mesh(tri * f)
    mesh = PatchedMesh(v, fc, np.zeros(len(fc), np.int32), [], {})
    mesh = assign_patches(mesh, g.file.patches, base)
    write_patched_stl(out / "fluid.stl", mesh, unit="m")
    return mesh, {"source": "file", "path": str(src), "unit": g.file.unit, "volume_stl": mesh.volume(),
                  "n_triangles": len(fc),
                  "patches": {n: int((mesh.group == i + 1).sum()) for i, n in enumerate(mesh.names)}}


def repair_stage(in_stl, out_stl, *, dx=None, max_hole=None) -> dict:
    from .preview import mesh_png
    from .repair import repair
    t0 = time.perf_counter()
    mesh = read_patched_stl(in_stl)
    fixed, rep = repair(mesh, dx=dx, max_hole=max_hole)
    write_patched_stl(out_stl, fixed, unit="m")
    out = Path(out_stl)
    mesh_png(out.with_suffix(".png"), fixed, title="repaired surface (y = 0)")
    man = _manifest([in_stl], [out_stl, out.with_suffix(".png")], t0, **rep.as_dict())
    write_json_atomic(out.with_name(out.stem + ".repair.json"), man)
    return man


def offset_stage(in_stl, out_dir, *, R: float, n_samples: int = 2000) -> dict:
    from .offset import build_shell, check_shell
    from .preview import mesh_png
    t0 = time.perf_counter()
    out = Path(out_dir)
    mesh = read_patched_stl(in_stl)
    (sv, sf), (ev, ef), (dv, df) = build_shell(mesh, R)
    t_build = time.perf_counter() - t0
    one = lambda v, f, name: write_patched_stl(out / name, PatchedMesh(v, f, np.ones(len(f), np.int32),
                                                                       [name[:-4]], {name[:-4]: "wall_noslip"}))
    one(sv, sf, "shell.stl")
    one(ev, ef, "fluid_ext.stl")
    one(dv, df, "dilated.stl")
    rep = check_shell(mesh, sv[sf], dv[df], R, n_samples=n_samples)
    mesh_png(out / "offset.png", read_patched_stl(out / "shell.stl"), title=f"wall shell, R = {R:.3g} m (y = 0)")
    files = [out / n for n in ("shell.stl", "fluid_ext.stl", "dilated.stl", "offset.png")]
    man = _manifest([in_stl], files, t0, build_s=round(t_build, 3), **rep.as_dict())
    write_json_atomic(out / "offset.json", man)
    return man


def phase_spec(scene, fluid_stl):
    """Phase regions of the scene's geometry (liquid duct region for the nozzle)."""
    from .lattice import PhaseSpec
    g = scene.geometry
    names = [p.name for p in scene.phases]
    rho0 = [p.rho0 for p in scene.phases]
    gas = scene.phase_index(g.gas_phase if g else None)
    regions = []
    if g is None or g.source == "nozzle":
        liq_name = g.liquid_phase if g else None
        liq = names.index(liq_name) if liq_name else (1 if len(names) > 1 else None)
        lf = Path(fluid_stl).with_name("liquid.stl")
        if liq is not None and lf.exists():
            regions.append((liq, _tri_file(lf)))
    else:
        base = Path(fluid_stl).parent
        for r in g.file.phase_regions:
            idx = names.index(r.phase)
            regions.append((idx, (tuple(r.box.lo), tuple(r.box.hi)) if r.box else _tri_file(base / r.file)))
        if g.file.default_phase:
            gas = names.index(g.file.default_phase)
    return PhaseSpec(gas, regions, rho0)


def patch_table(mesh: PatchedMesh) -> list[dict]:
    """Name, role and group of every patch, and the plane of each permeable one
    (PatchedMesh.patch_plane). The solve stage places the scene's inlets and outlets
    from this (pipeline.permeable)."""
    out = []
    for i, name in enumerate(mesh.names):
        row = {"name": name, "role": mesh.roles.get(name, "wall_noslip"), "group": i + 1}
        if row["role"] in ("inlet", "outlet") and np.any(mesh.group == i + 1):
            row.update(mesh.patch_plane(i + 1))
        out.append(row)
    return out


def lattice_stage(scene, fluid_stl, shell_stl, out_h5) -> dict:
    from .lattice import build_lattice
    from .preview import particles_png
    t0 = time.perf_counter()
    mesh = read_patched_stl(fluid_stl)
    R = _R(scene)
    res = build_lattice(mesh, _tri_file(shell_stl), scene.dx, R, phase_spec(scene, fluid_stl))
    ps = res.particles
    write_snapshot(out_h5, ps, time=0.0, step=0, dx=scene.dx, extra_fields=("group", "normal"),
                   scene_yaml=scene.to_yaml(), attrs={"patches": patch_table(mesh)})
    out = Path(out_h5)
    particles_png(out.with_suffix(".png"), ps.x, ps.kind, ps.phase, ps.extra["group"], scene.dx,
                  title=f"{scene.name}: lattice dx = {scene.dx:.4g} m")
    rep = {"dx": scene.dx, "R": R, "origin": res.origin, "shape": res.shape, "counts": res.counts,
           "volumes": res.volumes, "bbox": [ps.x.min(0), ps.x.max(0)],
           "volume_rel_error": res.volumes["fluid_lattice"] / res.volumes["fluid_mesh"] - 1.0,
           "patches": {n: int((ps.extra["group"] == i + 1).sum()) for i, n in enumerate(mesh.names)}}
    man = _manifest([fluid_stl, shell_stl], [out_h5, out.with_suffix(".png")], t0, **rep)
    write_json_atomic(out.with_suffix(".json"), man)
    return man


def pack_stage(scene, in_h5, fluid_stl, shell_stl, out_h5, *, max_iter=300, tol=1e-3, tol_released=5e-4,
               stall=0.02, window=20, pull=0.1, floor=1.0, floor_thin=0.5, pull_thin=0.0, band_dx=None, dither=True, members=True,
               seed=0, kappa=0.0) -> dict:
    from .packing import pack
    from .preview import particles_png
    t0 = time.perf_counter()
    ps, attrs = read_snapshot(in_h5)
    mesh = read_patched_stl(fluid_stl)
    out_ps, rep = pack(ps, mesh, _tri_file(shell_stl), dx=scene.dx, h=scene.h, R=_R(scene),
                       kernel=scene.kernel, max_iter=max_iter, tol=tol, tol_released=tol_released,
                       stall=stall, window=window, pull=pull, floor=floor, floor_thin=floor_thin, pull_thin=pull_thin,
                       band=None if band_dx is None else band_dx * scene.dx, dither=dither, members=members, seed=seed,
                       kappa=kappa, log=print)
    write_snapshot(out_h5, out_ps, time=0.0, step=0, dx=scene.dx, extra_fields=("group", "normal"),
                   scene_yaml=scene.to_yaml(), attrs={"patches": patch_table(mesh)})
    out = Path(out_h5)
    particles_png(out.with_suffix(".png"), out_ps.x, out_ps.kind, out_ps.phase, out_ps.extra["group"],
                  scene.dx, title=f"{scene.name}: packed, {rep.iterations} iterations")
    man = _manifest([in_h5, fluid_stl, shell_stl], [out_h5, out.with_suffix(".png")], t0,
                    before=rep.before, after=rep.after, n_moving=rep.n_moving, n_support=rep.n_support,
                    iterations=rep.iterations, converged=rep.converged, criterion=rep.criterion,
                    pack_s=round(rep.wall_s, 3), pack_times_s={k: round(v, 3) for k, v in rep.times_s.items()},
                    sides=rep.sides, n_thin_wall_layer=rep.n_thin_wall_layer,
                    residual_history=rep.residual_history)
    write_json_atomic(out.with_suffix(".json"), man)
    return man


def settled_particles(ps, end):
    """The packed particles ``ps`` in the settling's end state ``end`` (a
    :class:`~pipeline.geometry.settling.SettledState`): those gone left out, the others
    at their settled positions, and fluid that became an outlet's buffer given that
    patch's group and the normal of its buffers in ``ps`` (into the domain)."""
    rows, at = match_by_id(ps.id, end.id)
    ps = ps.take(rows)  # in id order, as end's ``at``
    became = np.flatnonzero((ps.kind == Kind.FLUID) & (end.kind[at] == Kind.BUFFER))
    ps.x[:] = end.x[at]
    ps.kind[:] = end.kind[at]
    ps.extra["group"][:] = end.group[at]
    for g in np.unique(ps.extra["group"][became]):
        mine = became[ps.extra["group"][became] == g]
        template = np.setdiff1d(np.flatnonzero((ps.kind == Kind.BUFFER) & (ps.extra["group"] == g)), mine)
        ps.extra["normal"][mine] = ps.extra["normal"][template[0]]
    return ps


def settle_stage(scene_path, in_h5, out_h5, *, steps: int, factor: float = 0.98) -> dict | None:
    """packed.h5 -> settled.h5 (the packed file in the settling's end state:
    :func:`settled_particles`), settled.json, settled.png (:mod:`pipeline.geometry.settling`).
    Under mpiexec every rank runs its part and rank 0 writes the files and returns the
    manifest; the other ranks return None."""
    import json

    from solver.parallel.comm import world

    from ..scene import load_scene
    from .preview import particles_png
    from .settling import settle
    t0 = time.perf_counter()
    scene = load_scene(scene_path)
    ps, attrs = read_snapshot(in_h5)
    if steps > 0:
        end, rep = settle(scene_path, in_h5, steps=steps, factor=factor, log=print)
        if end is None:
            return None
        ps = settled_particles(ps, end)
        report = {"steps": rep.steps, "factor": rep.factor, "settle_s": round(rep.wall_s, 3),
                  "displacement_dx": {"max": rep.displacement_dx[0], "rms": rep.displacement_dx[1]},
                  "not_settled": rep.not_settled, "changed_kind": rep.changed_kind, "history": rep.history}
    elif world().rank != 0:
        return None  # rank 0 copies the start
    else:
        report = {"steps": 0}
    keep = {"patches": json.loads(attrs["patches"])} if "patches" in attrs else {}
    write_snapshot(out_h5, ps, time=0.0, step=0, dx=scene.dx, extra_fields=tuple(ps.extra),
                   scene_yaml=scene.to_yaml(), attrs=keep)
    out = Path(out_h5)
    particles_png(out.with_suffix(".png"), ps.x, ps.kind, ps.phase, ps.extra.get("group", ps.kind), scene.dx,
                  title=f"{scene.name}: settled, {steps} damped steps")
    man = _manifest([in_h5], [out_h5, out.with_suffix(".png")], t0, **report)
    write_json_atomic(out.with_suffix(".json"), man)
    return man
