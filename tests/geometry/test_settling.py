"""`airblast settle`: the damped run under the solver's own equations brings a disturbed
start to rest where the solver's forces balance (Colagrossi et al. 2012)."""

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


def _scene(initial: dict, walls_inside: int = 0) -> dict:
    # the tiny nozzle's gas: gamma 1, c = 340 m/s, p_back / (rho0 c^2) = 0.2
    w = walls_inside * DX
    return {"name": "settle", "dim": 3, "dx": DX, "h_over_dx": 1.0,
            "domain": {"lo": [0.0, -w, 0.0], "hi": [N * DX, N * DX + w, N * DX], "periodic": [True, False, True]},
            "phases": [{"name": "gas", "rho0": 13.2, "mu": 1.861e-5, "gamma": 1.0, "c": 340.0, "p_back": 3.0e5}],
            "physics": {"viscosity": True},
            "time": {"t_end": 1e-3, "output_interval": 1e-3},
            "output": {"checkpoint_every": 100000},
            "initial": initial}


@pytest.fixture(scope="module")
def disturbed(tmp_path_factory):
    """A lattice between two walls with its fluid moved by up to 0.15 dx (the order of
    what the packing leaves near a wall), as a particle file, and its scene."""
    d = tmp_path_factory.mktemp("settle")
    ps = box_lattice(parse_scene(_scene({"fill": "box", "walls": [{"side": "y-"}, {"side": "y+"}]})))
    fluid = ps.kind == Kind.FLUID
    ps.x[fluid] += np.random.default_rng(1).uniform(-0.15, 0.15, (int(fluid.sum()), 3)) * DX
    start = d / "start.h5"
    write_snapshot(start, ps, time=0.0, step=0, dx=DX, extra_fields=tuple(ps.extra))
    scene = d / "scene.yaml"
    # a particle file's domain holds its walls (the box lattice puts them outside)
    scene.write_text(yaml.safe_dump(_scene({"fill": "file", "path": str(start)}, walls_inside=3)))
    return scene, start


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
