"""`airblast settle`: the damped run under the solver's own equations brings a disturbed
start to rest where the solver's forces balance (Colagrossi et al. 2012)."""

import json

import numpy as np
import pytest
import yaml

from pipeline.geometry.stages import settle_stage
from pipeline.scene import parse_scene
from pipeline.solve import box_lattice, solve
from solver.io import latest_checkpoint, read_checkpoint, read_snapshot, write_snapshot
from solver.particles import Kind

DX = 1e-4
N = 10  # fluid cells per axis (a periodic axis holds 3 kernel radii at least)


def _scene(initial: dict, walls_inside: int = 0, nx: int = N) -> dict:
    # the tiny nozzle's gas: gamma 1, c = 340 m/s, p_back / (rho0 c^2) = 0.2
    w = walls_inside * DX
    return {"name": "settle", "dim": 3, "dx": DX, "h_over_dx": 1.0,
            "domain": {"lo": [0.0, -w, 0.0], "hi": [nx * DX, N * DX + w, N * DX], "periodic": [True, False, True]},
            "phases": [{"name": "gas", "rho0": 13.2, "mu": 1.861e-5, "gamma": 1.0, "c": 340.0, "p_back": 3.0e5}],
            "physics": {"viscosity": True},
            "time": {"t_end": 1e-3, "output_interval": 1e-3},
            "output": {"checkpoint_every": 100000},
            "initial": initial}


def _disturbed(d, nx: int = N, u: float = 0.0):
    """A lattice between two walls (y) with its fluid moved by up to 0.15 dx (the order of
    what the packing leaves near a wall) and moving at ``u`` along x, as a particle file,
    and its scene."""
    walls = {"fill": "box", "walls": [{"side": "y-"}, {"side": "y+"}]}
    ps = box_lattice(parse_scene(_scene(walls, nx=nx)))
    fluid = ps.kind == Kind.FLUID
    ps.x[fluid] += np.random.default_rng(1).uniform(-0.15, 0.15, (int(fluid.sum()), 3)) * DX
    ps.v[fluid, 0] = u
    start = d / "start.h5"
    write_snapshot(start, ps, time=0.0, step=0, dx=DX, extra_fields=tuple(ps.extra))
    scene = d / "scene.yaml"
    # a particle file's domain holds its walls (the box lattice puts them outside)
    scene.write_text(yaml.safe_dump(_scene({"fill": "file", "path": str(start)}, walls_inside=3, nx=nx)))
    return scene, start


@pytest.fixture(scope="module")
def disturbed(tmp_path_factory):
    return _disturbed(tmp_path_factory.mktemp("settle"))


def _speed_after(scene, particles, steps, tmp_path):
    """max |u| / c of the fluid after ``steps`` free steps from ``particles`` at rest."""
    solve(scene, tmp_path / "run", overrides={"initial": {"fill": "file", "path": str(particles)}},
          progress=False, max_steps=steps)
    ps, _ = read_checkpoint(latest_checkpoint(tmp_path / "run"))
    return np.linalg.norm(ps.v[ps.kind == Kind.FLUID], axis=1).max() / 340.0


def test_settling_brings_a_disturbed_start_to_rest(disturbed, tmp_path):
    scene, start = disturbed
    out = tmp_path / "settled.h5"
    man = settle_stage(scene, start, out, steps=400, factor=0.98)
    before, _ = read_snapshot(start)
    after, _ = read_snapshot(out)
    # only the fluid's positions change; every particle and field is kept
    assert np.array_equal(before.id, after.id) and np.array_equal(before.kind, after.kind)
    assert np.array_equal(before.m, after.m)
    solid = before.kind != Kind.FLUID
    assert np.array_equal(before.x[solid], after.x[solid])
    assert man["not_settled"] == 0 and 0.0 < man["displacement_dx"]["max"] < 1.0  # moved, not reordered
    # the residual force falls by more than 10x over the settling
    first, last = man["history"][0]["gas"], man["history"][-1]["gas"]
    assert last["a_rms_h_over_c2"] < 0.1 * first["a_rms_h_over_c2"]
    # and a free run from the settled start stays far nearer rest than from the disturbed one
    u_disturbed = _speed_after(scene, start, 100, tmp_path / "a")
    u_settled = _speed_after(scene, out, 100, tmp_path / "b")
    assert u_settled < 0.1 * u_disturbed, (u_settled, u_disturbed)


def test_no_settling_copies_the_start(disturbed, tmp_path):
    scene, start = disturbed
    man = settle_stage(scene, start, tmp_path / "copy.h5", steps=0)
    a, _ = read_snapshot(start)
    b, _ = read_snapshot(tmp_path / "copy.h5")
    assert man["steps"] == 0 and np.array_equal(a.x, b.x) and np.array_equal(a.id, b.id)


def test_settled_file_is_the_end_state():
    """Fluid that went through an outlet is written as that outlet's buffer, and a buffer
    deleted beyond R is left out instead of put back where the outflow now sits."""
    from pipeline.geometry.settling import SettledState
    from pipeline.geometry.stages import settled_particles
    F, B, M = Kind.FLUID, Kind.BUFFER, Kind.MARKER
    x = np.arange(18, dtype=float).reshape(6, 3) * DX
    ps = box_lattice(parse_scene(_scene({"fill": "box"}))).take(np.arange(6))
    ps.x[:] = x
    ps.kind[:] = [F, F, F, B, B, M]
    ps.extra["group"] = np.array([0, 0, 0, 5, 5, 5], np.int32)
    ps.extra["normal"] = np.array([[0, 0, 0]] * 3 + [[0, 0, -1.0]] * 3)
    ids = ps.id.copy()
    keep = [0, 1, 2, 3, 5]  # the buffer ids[4] was deleted
    end = SettledState(id=ids[keep][::-1], x=(x[keep] + 0.5 * DX)[::-1],
                       kind=np.array([F, F, B, B, M], np.int8)[::-1], group=np.array([0, 0, 5, 5, 5])[::-1])
    out = settled_particles(ps, end)
    assert list(out.id) == list(ids[keep]) and out.next_id == ps.next_id
    assert np.array_equal(out.x, x[keep] + 0.5 * DX)
    assert list(out.kind) == [F, F, B, B, M]
    assert out.extra["group"][2] == 5 and np.array_equal(out.extra["normal"][2], [0, 0, -1.0])
    assert np.array_equal(out.extra["normal"][:2], np.zeros((2, 3)))


@pytest.mark.mpi
def test_two_ranks_settle_as_one(tmp_path, mpirun):
    """`mpiexec -n 2 airblast settle` (slabs, migration, reduced history, gathered end
    state) writes the serial settled file: ids, kinds and masses equal, positions and the
    history's figures within 1e-10 relative (the sums' order differs between ranks:
    tests/solver/test_mpi.py). The box is longest along x, so the slabs cut x, and the
    fluid starts at 0.1 c along x: it travels about 1 dx while the damping stops it, so
    particles cross both cuts. (A run without migration would still match here: the
    halo goes by position, and a stray particle stays within R of its slab.)"""
    scene, start = _disturbed(tmp_path, nx=16, u=0.1 * 340.0)
    steps = 60
    settle_stage(scene, start, tmp_path / "serial.h5", steps=steps, factor=0.98)
    r = mpirun(2, ["-m", "pipeline.cli", "settle", str(scene), "--in", str(start), "--out",
                   str(tmp_path / "two.h5"), "--steps", str(steps), "--factor", "0.98", "--threads-per-rank", "1"])
    assert r.stdout.count("damped steps in") == 1  # rank 0 reports
    a, _ = read_snapshot(tmp_path / "serial.h5")
    b, _ = read_snapshot(tmp_path / "two.h5")
    assert np.array_equal(a.id, b.id) and np.array_equal(a.kind, b.kind) and np.array_equal(a.m, b.m)
    moved = np.abs(b.x - a.x).max()
    assert moved < 1e-10 * np.abs(a.x).max(), moved
    ha = json.loads((tmp_path / "serial.json").read_text())["history"]
    hb = json.loads((tmp_path / "two.json").read_text())["history"]
    assert [h["step"] for h in ha] == [h["step"] for h in hb]
    for x, y in zip(ha, hb):
        for k, v in x["gas"].items():
            assert y["gas"][k] == pytest.approx(v, rel=1e-8), (x["step"], k)
    # the fluid went along x by about 1 dx (the comparison is of a run that migrated)
    dxs = (a.x - read_snapshot(start)[0].x)[a.kind == Kind.FLUID, 0]
    assert np.median(dxs) > 0.5 * DX, np.median(dxs) / DX
