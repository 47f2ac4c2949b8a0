import h5py
import numpy as np

from pipeline.post.average import write_average
from pipeline.post.common import Axis


def test_steady_linear_field_exact_mean_zero_rms(synth, tmp_path):
    dx = 0.1
    x = synth.lattice((-1, -1, -1), (1, 1, 1), dx)
    v = np.stack([0.3 + 0.0 * x[:, 0], -0.2 + 0 * x[:, 0], 2.0 + 0.5 * x[:, 1]], 1)  # u_z linear in y
    phase = (x[:, 0] < 0).astype(np.int8)  # liquid (phase 1) in x < 0
    for s in range(3):
        synth.write_snapshot(tmp_path, s, 0.1 * s, dx, x=x, v=v, phase=phase)
    out = tmp_path / "avg.h5"
    write_average(tmp_path, out, axis=Axis(2), plane_normal=1, plane_offset=0.05, plane_cell=dx,
                  bounds=((-1, -1, -1), (1, 1, 1)), u_ref=2.0, png=tmp_path / "a.png")
    with h5py.File(out) as h5:
        g = h5["plane"]
        uz, rms = g["mean/u_z"][...], g["rms/u_z"][...]
        alpha = g["mean/alpha_l"][...]
        ca, cb = g["centres_0"][...], g["centres_1"][...]   # x and z
        ti = g["turbulent_intensity"][...]
        crown_rms = h5["crown/rms/u_theta"][...]
    assert (rms == 0).all() and np.nanmax(ti) == 0 and np.nanmax(crown_rms) == 0
    inner = slice(3, -3)
    np.testing.assert_allclose(uz[inner, inner], 2.0 + 0.5 * 0.05, rtol=1e-12)
    X = ca[:, None] + 0 * cb[None, :]
    far = np.abs(X) > 0.35
    np.testing.assert_allclose(alpha[far & (X < 0)], 1.0)
    np.testing.assert_allclose(alpha[far & (X > 0)], 0.0, atol=1e-15)


def test_solid_rotation_cylindrical_components(synth, tmp_path):
    dx, om, U = 0.1, 3.0, 1.5
    x = synth.lattice((-1, -1, 0), (1, 1, 1), dx)
    v = np.stack([-om * x[:, 1], om * x[:, 0], np.full(len(x), U)], 1)
    synth.write_snapshot(tmp_path, 0, 0.0, dx, x=x, v=v)
    synth.write_snapshot(tmp_path, 1, 0.1, dx, x=x, v=-v)   # reversed: mean 0, rms = |value|
    out = tmp_path / "avg.h5"
    write_average(tmp_path, out, axis=Axis(2), liquid_phase=None, crown_cell=0.1)
    with h5py.File(out) as h5:
        r = h5["crown/centres_0"][...]
        ut_rms = h5["crown/rms/u_theta"][...]
        uz_mean, uz_rms = h5["crown/mean/u_z"][...], h5["crown/rms/u_z"][...]
        ur_rms = h5["crown/rms/u_r"][...]
    ok = (r > 0.2) & (r < 0.7)
    np.testing.assert_allclose(np.abs(uz_mean[ok, 3:-3]), 0, atol=1e-12)
    np.testing.assert_allclose(uz_rms[ok, 3:-3], U, rtol=1e-12)
    np.testing.assert_allclose(ur_rms[ok, 3:-3], 0, atol=1e-12)
    # u_theta = omega r: the crown Shepard average is biased towards larger r (more
    # particles there): measured +7.7 % at r = 2.5 h, +2.4 % at 4.5 h, +1.1 % at 6.5 h
    far = (r > 0.4) & (r < 0.7)
    np.testing.assert_allclose(ut_rms[far, 5], om * r[far], rtol=0.03)
