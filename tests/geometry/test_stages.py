"""Stage functions end to end on a user STL (pipe in mm, patches by plane)."""

import json

import numpy as np
import pytest
import trimesh

from pipeline.scene import parse_scene
from solver.particles import Kind


def _scene(path):
    return parse_scene({
        "name": "pipe", "dim": 3, "dx": "0.1 mm",
        "domain": {"lo": [-0.002, -0.002, -0.001], "hi": [0.002, 0.002, 0.003], "periodic": [False] * 3},
        "phases": [{"name": "gas", "preset": "paper_gas"}, {"name": "liquid", "preset": "paper_liquid"}],
        "time": {"t_end": 1e-3, "output_interval": 1e-4},
        "geometry": {"source": "file", "file": {
            "path": str(path), "unit": "mm",
            "patches": [{"name": "inlet", "role": "inlet", "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}},
                        {"name": "outlet", "role": "outlet", "plane": {"point": [0, 0, "2 mm"], "normal": [0, 0, 1]}},
                        {"name": "wall", "role": "wall_noslip"}],
            "phase_regions": [{"phase": "liquid", "box": {"lo": [-1, -1, "1 mm"], "hi": [1, 1, 1]}}]}}})


def test_user_stl_pipeline(tmp_path):
    from pipeline.geometry.stages import geometry_stage, lattice_stage, offset_stage, repair_stage
    m = trimesh.creation.cylinder(radius=1.0, height=2.0, sections=32)
    m.apply_translation([0, 0, 1.0])
    m.export(tmp_path / "pipe_mm.stl")
    scene = _scene(tmp_path / "pipe_mm.stl")
    g = geometry_stage(scene, tmp_path / "geo", scene_dir=tmp_path)
    assert g["patches"]["inlet"] > 0 and g["patches"]["outlet"] > 0
    assert g["volume_stl"] == pytest.approx(np.pi * 1e-6 * 2e-3, rel=0.01)
    repair_stage(tmp_path / "geo" / "fluid.stl", tmp_path / "rep" / "fluid.stl", dx=scene.dx)
    off = offset_stage(tmp_path / "rep" / "fluid.stl", tmp_path / "off", R=3 * scene.h, n_samples=200)
    assert off["passed"]
    lat = lattice_stage(scene, tmp_path / "rep" / "fluid.stl", tmp_path / "off" / "shell.stl",
                        tmp_path / "lat" / "particles.h5")
    assert abs(lat["volume_rel_error"]) < 0.03
    assert lat["counts"]["fluid_phase1"] > 0 and lat["counts"]["marker"] > 0
    assert (tmp_path / "lat" / "particles.png").stat().st_size > 1000
    rep = json.loads((tmp_path / "lat" / "particles.json").read_text())
    assert set(rep["outputs"]) == {str(tmp_path / "lat" / "particles.h5"), str(tmp_path / "lat" / "particles.png")}
    # pack: same snapshot layout (group, normal) in, out; escapes counted in the manifest
    from pipeline.geometry.stages import pack_stage
    from solver.io import read_snapshot
    man = pack_stage(scene, tmp_path / "lat" / "particles.h5", tmp_path / "rep" / "fluid.stl",
                     tmp_path / "off" / "shell.stl", tmp_path / "pack" / "packed.h5", max_iter=20)
    assert man["after"]["escaped"] == {"fluid": 0, "wall": 0}
    assert man["iterations"] <= 20 and "RMS displacement" in man["criterion"]
    a = man["after"]["first_wall_layer"]["surface_dist_minus_half_dx_rms"]
    assert a < man["before"]["first_wall_layer"]["surface_dist_minus_half_dx_rms"]
    lat_ps, _ = read_snapshot(tmp_path / "lat" / "particles.h5")
    ps, _ = read_snapshot(tmp_path / "pack" / "packed.h5")
    assert ps.n == lat_ps.n and np.array_equal(ps.id, lat_ps.id)
    # kinds kept, but for the surface layer's dithered sides (fluid <-> wall, in the manifest)
    changed = ps.kind != lat_ps.kind
    sd = man["sides"]
    assert changed.sum() == sd["fluid_to_wall"] + sd["wall_to_fluid"] > 0
    assert set(np.unique(ps.kind[changed])) | set(np.unique(lat_ps.kind[changed])) == {Kind.FLUID, Kind.WALL}
    assert ps.extra["normal"].shape == (ps.n, 3) and ps.extra["group"].shape == (ps.n,)
    assert json.loads((tmp_path / "pack" / "packed.json").read_text())["converged"] == man["converged"]
