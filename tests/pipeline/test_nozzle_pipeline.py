"""The nozzle pipeline's glue: boundaries placed from a lattice file's patch table, the
lattice -> solver layout, the cost estimate, nondim from a scene, and the run checks."""

import math

import numpy as np
import pytest

from pipeline.estimate import estimate
from pipeline.permeable import inlet_velocity, lattice_to_solver, resolve_boundaries
from pipeline.post.nondim import PAPER_TABLE3, from_geometry_scene, nondim_numbers
from pipeline.scene import SceneError, parse_scene
from pipeline.solve import lattice_kernel_sum, mass_function, prepare
from solver.particles import Kind, ParticleSet

DX = 1e-4


def _scene(**over):
    data = {
        "name": "mini", "dim": 3, "dx": DX,
        "domain": {"lo": [-2e-3, -2e-3, -1e-3], "hi": [2e-3, 2e-3, 1e-3], "periodic": [False] * 3},
        "phases": [{"name": "gas", "preset": "paper_gas"}, {"name": "liquid", "preset": "paper_liquid"}],
        "time": {"t_end": 1e-6, "output_interval": 1e-6},
        "geometry": {"source": "nozzle"},
        "boundaries": [{"name": "inlet_a", "type": "inlet", "phase": "gas",
                        "velocity": {"profile": "turbulent", "U": 10.0, "swirl": 0.5, "ramp": 1e-6}},
                       {"name": "outlet", "type": "outlet", "phase": "gas", "pressure": 100.0}],
    }
    data.update(over)
    return parse_scene(data)


def _table(normal_in=(0.0, 0.0, 1.0)):
    """Patch table as `airblast lattice` writes it: an annulus inlet at z = -1 mm
    (r 0.3-0.8 mm) and a disc outlet at z = +1 mm (r 1.5 mm), walls."""
    r_in, r_out, R = 0.3e-3, 0.8e-3, 1.5e-3
    return [{"name": "inlet_a", "role": "inlet", "group": 1, "normal": list(normal_in),
             "centre": [0.0, 0.0, -1e-3], "r_in": r_in, "r_out": r_out, "area": math.pi * (r_out**2 - r_in**2)},
            {"name": "outlet", "role": "outlet", "group": 2, "normal": [0.0, 0.0, -1.0],
             "centre": [0.0, 0.0, 1e-3], "r_in": 0.0, "r_out": R, "area": math.pi * R**2},
            {"name": "wall_nozzle", "role": "wall_noslip", "group": 3},
            {"name": "wall_cavity", "role": "wall_slip", "group": 4}]


def _particles():
    """Markers on the inlet plane, two buffer layers behind them, liquid and gas fluid
    and a wall layer next to the liquid: the kinds and groups of a lattice file."""
    g = (np.arange(-8, 8) + 0.5) * DX
    X, Y = np.meshgrid(g, g, indexing="ij")
    r = np.hypot(X, Y).ravel()
    ring = (r > 0.3e-3) & (r < 0.8e-3)
    xy = np.column_stack([X.ravel(), Y.ravel()])[ring]
    mk = np.column_stack([xy, np.full(len(xy), -1e-3)])
    bf = np.concatenate([mk - [0, 0, (k + 0.5) * DX] for k in range(2)])
    liquid = np.array([[0.0, 0.0, 0.0], [DX, 0.0, 0.0]])
    gas = np.array([[0.0, 1e-3, 0.0]])
    wall = np.array([[2 * DX, 0.0, 0.0]])
    x = np.concatenate([mk, bf, liquid, gas, wall])
    kind = np.concatenate([np.full(len(mk), Kind.MARKER), np.full(len(bf), Kind.BUFFER),
                           [Kind.FLUID] * 3, [Kind.WALL]]).astype(np.int8)
    phase = np.concatenate([np.zeros(len(mk) + len(bf)), [1, 1, 0], [0]]).astype(np.int8)
    ps = ParticleSet.create(x, 1.0, rho=np.where(phase == 1, 1233.0, 13.2), phase=phase, kind=kind)
    ps.extra["group"] = np.concatenate([np.ones(len(mk) + len(bf)), [0, 0, 0], [3]]).astype(np.int32)
    ps.extra["normal"] = np.zeros((ps.n, 3))
    ps.extra["normal"][-1] = [-1.0, 0.0, 0.0]  # the wall's face towards the liquid
    return ps, len(mk)


def test_boundaries_placed_from_the_patch_table():
    sc = resolve_boundaries(_scene(), _table(), "lattice.h5")
    a, o = sc.boundaries
    assert (a.axis, a.normal, a.position) == ("z", [0.0, 0.0, 1.0], -1e-3)
    assert a.r_in == pytest.approx(0.3e-3) and a.r_out == pytest.approx(0.8e-3)
    assert o.normal == [0.0, 0.0, -1.0] and o.r_in == 0.0
    assert o.region.lo[:2] == pytest.approx([-1.5e-3, -1.5e-3])


@pytest.mark.parametrize("change, message", [
    (lambda t: t[0].update(normal=[0.0, 0.6, 0.8]), "not a coordinate axis"),
    (lambda t: t[1].update(role="inlet"), "type 'outlet'"),
    (lambda t: t.append({"name": "inlet_b", "role": "inlet", "group": 5, "normal": [0, 0, 1],
                         "centre": [0, 0, -1e-3], "r_in": 0.0, "r_out": 1e-4, "area": 3e-8}), "inlet_b"),
])
def test_patch_table_mismatch_is_refused_naming_the_patch(change, message):
    t = _table()
    change(t)
    with pytest.raises(SceneError, match=message):
        resolve_boundaries(_scene(), t, "lattice.h5")


def test_normal_pointing_out_of_the_domain_is_refused():
    with pytest.raises(SceneError, match="points out of the domain"):
        resolve_boundaries(_scene(), _table(normal_in=(0.0, 0.0, -1.0)), "lattice.h5")


def test_lattice_file_to_solver_layout():
    sc = resolve_boundaries(_scene(), _table(), "lattice.h5")
    ps, n_mk = _particles()
    ps = lattice_to_solver(sc, ps, _table(), mass_function(sc))
    mk = ps.kind == Kind.MARKER
    bf = ps.kind == Kind.BUFFER
    assert np.all(ps.extra["patch"][mk | bf] == 0) and np.all(ps.extra["patch"][~(mk | bf)] == -1)
    # each buffer points at the marker straight upstream of it
    pos = {int(i): k for k, i in enumerate(ps.id)}
    src = np.array([pos[int(i)] for i in ps.extra["marker_id"][bf]])
    assert np.allclose(ps.x[src][:, :2], ps.x[bf][:, :2])
    # imposed velocity = the eq 12 profile; a ramped inlet starts at rest
    assert np.allclose(ps.extra["u_imposed"][mk], inlet_velocity(sc.boundaries[0], ps.x[mk], 3))
    assert np.abs(ps.extra["u_imposed"][mk]).max() > 5.0 and np.all(ps.v == 0.0)
    assert np.all(ps.extra["recycle"][bf] == 1) and np.all(ps.extra["recycle"][mk] == 0)
    # the wall beside the liquid takes the liquid phase, and masses give rho0 on the lattice
    w = ps.kind == Kind.WALL
    assert ps.phase[w][0] == 1
    # walls keep the lattice's normal (their Adami state sums that face only); markers
    # and buffers carry their patch's
    assert np.allclose(ps.extra["normal"][w], [[-1.0, 0.0, 0.0]])
    assert np.allclose(ps.extra["normal"][mk | bf], [0.0, 0.0, 1.0])
    ksum = lattice_kernel_sum(3, sc.h, DX)
    assert ps.m[w][0] == pytest.approx(1233.0 / ksum) and ps.m[mk][0] == pytest.approx(13.2 / ksum)


def test_geometry_scene_without_particle_file_is_refused():
    with pytest.raises(SceneError, match="--particles"):
        prepare(_scene())


def test_estimate_time_step_is_eq9_at_the_fastest_inlet():
    sc = _scene(boundaries=[{"name": "inlet_stage1", "type": "inlet", "phase": "gas",
                             "velocity": {"profile": "uniform", "U": 20.0, "swirl": 1.0}},
                            {"name": "outlet", "type": "outlet", "phase": "gas", "pressure": 0.0}])
    e = estimate(sc)
    nz = sc.geometry.nozzle
    contraction = (nz.stage1_r_out**2 - nz.stage1_r_in**2) / nz.stage1_exit_r_out**2
    u = 20.0 * contraction * math.sqrt(2.0)
    assert e["u_max_expected"] == pytest.approx(u)
    assert e["dt"] == pytest.approx(0.5 * DX / (u + 340.0))
    assert e["particles"]["fluid"] > 0 and e["steps"] == math.ceil(1e-6 / e["dt"])


def test_nondim_of_the_paper_L2_scene_matches_table3():
    kw, case = from_geometry_scene("config/paper_L2.yaml")
    assert case == "paper_L2"
    nd = nondim_numbers(**kw)
    ref = PAPER_TABLE3["paper_L2"]
    for key in ("GLR", "M_F", "We_l"):
        assert nd[key] == pytest.approx(ref[key], rel=0.03), key
    assert nd["We_g"]["stage2"] == pytest.approx(ref["We_g"], rel=0.03)


def test_check_fails_every_stage_of_an_empty_results_dir(tmp_path):
    from pipeline.check import checks
    res = checks(tmp_path)
    assert len(res) == 15 and not any(ok for ok, _ in res.values())
