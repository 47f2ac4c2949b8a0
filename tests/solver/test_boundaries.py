"""Inlet profiles (eq 12 swirl), permeable patches, and their bad-input refusals."""


import numpy as np
import pytest
import yaml

from pipeline.scene import SceneError, load_scene
from pipeline.solve import initial_particles, solve
from pipeline.validation import scene_path
from solver.boundaries import profiles
from solver.io import list_snapshots, read_snapshot
from solver.particles import Kind


@pytest.mark.parametrize("kind", ["uniform", "laminar", "turbulent"])
@pytest.mark.parametrize("r_in", [0.0, 0.5e-3])
def test_axial_profiles_have_the_bulk_velocity(kind, r_in):
    r = np.linspace(r_in, 2.5e-3, 20001)
    u = profiles.axial_profile(r, r_in, 2.5e-3, kind, 100.0)
    mean = np.trapezoid(u * r, r) / np.trapezoid(r, r)
    assert mean == pytest.approx(100.0, rel=1e-4)
    if kind != "uniform":  # zero at the walls (the pipe's axis is no wall)
        assert u[-1] == pytest.approx(0.0, abs=1e-9)
        if r_in > 0:
            assert u[0] == pytest.approx(0.0, abs=1e-9)


def test_pipe_laminar_is_poiseuille():
    r = np.array([0.0, 0.5])
    assert profiles.axial_profile(r, 0.0, 1.0, "laminar", 1.0) == pytest.approx([2.0, 1.5])


@pytest.mark.parametrize("S", [1.0, -1.0, 0.4])
def test_swirl_number_of_the_imposed_profile_is_the_requested_one(S):
    ri, ro, d = 0.5e-3, 2.5e-3, 0.2e-3
    C = profiles.swirl_scale(S, ri, ro, d, "turbulent", 100.0)
    r = np.linspace(ri, ro, 8001)
    ut = C * profiles.swirl_shape(r, ri, ro, d)
    uz = profiles.axial_profile(r, ri, ro, "turbulent", 100.0)
    assert profiles.swirl_number(r, ut, uz, ro) == pytest.approx(S, rel=1e-4)  # two radial grids
    # constant angular momentum r u_theta = C in the free flow (paper section 5)
    free = (r > ri + d) & (r < ro - d)
    assert np.allclose(r[free] * ut[free], C)


def _channel():
    return yaml.safe_load(scene_path("open-channel").read_text())


def _load(tmp_path, data):
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(data))
    return load_scene(p), p


@pytest.mark.parametrize("edit,needle", [
    (lambda d: d["boundaries"][0].update(normal=[-1.0, 0.0]), "points out of the domain"),
    (lambda d: d["boundaries"][1].pop("pressure"), "needs 'pressure'"),
    (lambda d: d["boundaries"][0]["velocity"].update(U=-1.0), "negative or zero flow rate"),
])
def test_bad_patches_refused_naming_the_patch(tmp_path, edit, needle):
    d = _channel()
    edit(d)
    with pytest.raises(SceneError) as e:
        _load(tmp_path, d)
    msg = str(e.value)
    assert needle in msg and ("patch 'inlet'" in msg or "patch 'outlet'" in msg)


def test_patch_without_particles_refused(tmp_path):
    d = _channel()
    d["boundaries"][0]["region"] = {"lo": [0.0, 2.0], "hi": [0.0, 3.0]}
    scene, p = _load(tmp_path, d)
    with pytest.raises(SceneError, match="patch 'inlet'.*no lattice node"):
        initial_particles(scene, p)


def test_markers_and_buffers_set_up(tmp_path):
    scene, p = _load(tmp_path, _channel())
    ps = initial_particles(scene, p)
    mk = ps.kind == Kind.MARKER
    for ip in (0, 1):
        assert (mk & (ps.extra["patch"] == ip)).sum() == 10
        assert ((ps.kind == Kind.BUFFER) & (ps.extra["patch"] == ip)).sum() == 30  # 3 layers >= R
    # normals point into the domain
    xm = ps.x[mk] + 1e-6 * ps.extra["normal"][mk]
    assert np.all((xm[:, 0] > 0) & (xm[:, 0] < 5))


def test_inflow_creates_new_ids_and_balances_mass(tmp_path):
    d = _channel()
    d["time"] = {"t_end": 2.0, "output_interval": 1.0}
    scene, p = _load(tmp_path, d)
    solve(p, tmp_path / "run", progress=False)
    ids_seen = set()
    for s in list_snapshots(tmp_path / "run"):
        ps, at = read_snapshot(s)
        assert len(np.unique(ps.id)) == ps.n
        assert ps.next_id > ps.id.max()
        ids_seen |= set(ps.id.tolist())
    ps0, _ = read_snapshot(list_snapshots(tmp_path / "run")[0])
    assert ps.next_id > ps0.next_id  # inflow made new particles with new ids
    mass = __import__("json").loads(at["boundary_mass"])
    assert mass["inlet"] > 0 and mass["outlet"] < 0
    fl = ps.kind == Kind.FLUID
    # fluid mass now = initial + in - out, exactly (constant particle masses)
    fl0 = ps0.kind == Kind.FLUID
    assert ps.m[fl].sum() == pytest.approx(ps0.m[fl0].sum() + mass["inlet"] + mass["outlet"], rel=1e-12)


def test_buffer_of_another_phase_keeps_its_own_density(tmp_path):
    """A particle of another phase leaving by an outlet (the tiny nozzle's liquid sheet at
    its gas outlet) takes the marker's pressure but its own phase's density: with the
    marker's density its volume m / rho was 100 x its own here."""
    from solver.scheme import Scheme
    from pipeline.solve import solver_config
    d = _channel()
    d["phases"].append({"name": "heavy", "rho0": 100.0, "mu": 0.1, "gamma": 7.0, "c": 30.0})
    scene, p = _load(tmp_path, d)
    ps = initial_particles(scene, p)
    sch = Scheme(solver_config(scene))
    out = np.nonzero((ps.kind == Kind.BUFFER) & (ps.extra["patch"] == 1))[0]
    ps.phase[out[::2]] = 1
    nl = sch.neighbours(ps)
    sch.boundaries.impose(ps, nl, ps.v.copy(), sch.cfg.box)
    heavy, light = out[::2], out[1::2]
    assert np.allclose(ps.p[heavy], ps.p[light].mean(), atol=1e-9)  # the outlet's p = 0
    assert np.allclose(ps.rho[heavy], 100.0) and np.allclose(ps.rho[light], 1.0)
    assert np.allclose(ps.vol[heavy], ps.m[heavy] / 100.0)
