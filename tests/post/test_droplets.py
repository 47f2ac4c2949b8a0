
import h5py
import numpy as np
import pytest

from pipeline.post.droplets import (equivalent_diameter, find_droplets, label_particles,
                                    label_particles_scipy, read_droplets, write_droplets)
from solver.io import read_snapshot



@pytest.mark.parametrize("dim", [1, 2, 3])
def test_union_find_matches_scipy_csgraph(dim):
    rng = np.random.default_rng(dim)
    x = rng.random((3000, dim)) * [1.0, 0.5, 2.0][:dim]
    cut = {1: 3e-4, 2: 0.012, 3: 0.06}[dim]
    a, b = label_particles(x, cut), label_particles_scipy(x, cut)
    assert a.max() > 10 and a.max() < len(x) - 10  # non-trivial partition
    np.testing.assert_array_equal(a, b)


def test_cutoff_is_inclusive_and_gap_separates():
    dx = 1.0
    x = np.array([[0.0, 0], [1.5, 0], [3.5, 0]])  # gaps 1.5 (linked) and 2.0 (not)
    np.testing.assert_array_equal(label_particles(x, 1.5 * dx), [0, 0, 1])


def _spheres_run(synth, tmp_path, dx=1e-4):
    specs = [((0.0, 0.0, 0.0), 6 * dx, (1.0, 0.0, 2.0)),
             ((20 * dx, 0.0, 0.0), 4 * dx, (0.0, -3.0, 0.5)),
             ((0.0, 20 * dx, 5 * dx), 3 * dx, (0.2, 0.2, 0.2)),
             ((-20 * dx, 0, 0), 0.8 * dx, (9.0, 9.0, 9.0))]  # 1 particle: dismissed (< 2 dx)
    xs, vs, truth = [], [], []
    for c, r, u in specs:
        p = synth.ball(c, r, dx)
        xs.append(p)
        vs.append(np.tile(u, (len(p), 1)))
        truth.append((c, r, u, len(p)))
    x = np.concatenate(xs)
    synth.write_snapshot(tmp_path, 0, 0.0, dx, x=x, v=np.concatenate(vs), phase=1)
    return truth, dx


def test_spheres_diameter_velocity_centroid(synth, tmp_path):
    truth, dx = _spheres_run(synth, tmp_path)
    ps, attrs = read_snapshot(tmp_path / "snapshots" / "snap_00000000.h5")
    tab = find_droplets(ps, dx, liquid_phase=1)
    assert len(tab) == 3
    for k, (c, r, u, n) in enumerate(truth[:3]):
        assert tab.n_particles[k] == n
        # volume-equivalent diameter: exact for the lattice volume n dx^3 ...
        assert tab.diameter[k] == pytest.approx(equivalent_diameter(n * dx**3, 3), rel=1e-12)
        # ... and within the lattice error of the sphere's diameter (surface layer ~ dx / D)
        assert abs(tab.diameter[k] - 2 * r) < 0.5 * dx
        np.testing.assert_allclose(tab.centroid[k], c, atol=1e-12)
        np.testing.assert_allclose(tab.velocity[k], u, rtol=1e-12)
        assert tab.sphericity[k] > 0.95
        assert tab.detached[k]


def test_ligament_sphericity_and_attachment(synth):
    dx = 1.0
    lig = synth.lattice((0, 0, 0), (60, 2, 2), dx)          # long ligament touching a wall at x < 0
    wall = synth.lattice((-2, -2, -2), (0, 4, 4), dx)
    drop = synth.ball((0, 20, 0), 3, dx)
    x = np.concatenate([lig, wall, drop])
    kind = np.r_[np.zeros(len(lig)), np.ones(len(wall)), np.zeros(len(drop))].astype(np.int8)
    from solver.particles import ParticleSet
    ps = ParticleSet.create(x, 1.0, rho=1.0, phase=1, kind=kind)
    tab = find_droplets(ps, dx, liquid_phase=1)
    assert len(tab) == 2
    k_lig = int(np.argmax(tab.n_particles))
    assert not tab.detached[k_lig] and tab.detached[1 - k_lig]
    assert tab.sphericity[k_lig] < 0.1   # sqrt(lambda_min / lambda_max) ~ 2/60 for a rod


def test_write_and_read_droplets_file(synth, tmp_path):
    truth, dx = _spheres_run(synth, tmp_path)
    out = tmp_path / "drops.h5"
    s = write_droplets(tmp_path, out, png=tmp_path / "d.png")
    assert s["n_droplets"] == 3 and (tmp_path / "d.png").stat().st_size > 0
    tab = next(read_droplets(out))
    assert len(tab) == 3
    with h5py.File(out) as h5:
        g = h5["snap_00000000"]
        assert g["diameter"].attrs["unit"] == "m"
        ids = g["ids"][...]
        off = g["offsets"][...]
    assert off[-1] == len(ids) == sum(t[3] for t in truth[:3])
    assert not list(tmp_path.glob(".*.tmp"))
