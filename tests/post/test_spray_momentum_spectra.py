import math

import h5py
import numpy as np
import pytest

from pipeline.post.common import Axis
from pipeline.post.momentum import write_momentum
from pipeline.post.spectra import csd, peaks, write_spectra
from pipeline.post.spray import write_spray

DX = 1e-4


def test_spray_smd_of_known_spheres(synth, tmp_path):
    # two spheres in one crown cell (r in [1, 3] mm, z in [0, 2] mm), one in another
    specs = [((1.5e-3, 0, 1e-3), 5 * DX), ((0, 2e-3, 0.5e-3), 3 * DX), ((0, 0, 3e-3), 4 * DX)]
    x = np.concatenate([synth.ball(c, r, DX) for c, r in specs])
    for s in range(2):
        synth.write_snapshot(tmp_path, s, 1e-5 * s, DX, x=x, phase=1)
    out = tmp_path / "spray.h5"
    write_spray(tmp_path, out, r_edges=[0, 1e-3, 3e-3], z_edges=[0, 2e-3, 4e-3], png=tmp_path / "s.png")
    n = [len(synth.ball((0, 0, 0), r, DX)) for _, r in specs]
    D = np.cbrt(6 * np.array(n) * DX**3 / math.pi)  # volume-equivalent (lattice) diameters
    with h5py.File(out) as h5:
        smd, conc, vf, smd_z = (h5[k][...] for k in ("smd", "concentration", "volume_fraction", "smd_z"))
    assert smd[1, 0] == pytest.approx((D[0]**3 + D[1]**3) / (D[0]**2 + D[1]**2), rel=1e-12)
    assert smd[0, 1] == pytest.approx(D[2], rel=1e-12)
    assert abs(D[2] - 8 * DX) < 0.5 * DX            # lattice error of the sphere diameter
    vc = math.pi * ((3e-3) ** 2 - (1e-3) ** 2) * 2e-3
    assert conc[1, 0] == pytest.approx(2 / vc) and vf[1, 0] == pytest.approx((n[0] + n[1]) * DX**3 / vc)
    assert np.isnan(smd[0, 0])
    assert smd_z[0] == pytest.approx(smd[1, 0])


def test_momentum_flux_plug_flow_with_swirl(synth, tmp_path):
    dx, R, U, om, rho = 0.05, 1.0, 2.0, 3.0, 10.0
    x = synth.lattice((-1, -1, 0), (1, 1, 2), dx)
    x = x[np.hypot(x[:, 0], x[:, 1]) <= R]
    v = np.stack([-om * x[:, 1], om * x[:, 0], np.full(len(x), U)], 1)
    synth.write_snapshot(tmp_path, 0, 0.0, dx, x=x, v=v, rho=rho)
    out = tmp_path / "mom.h5"
    write_momentum(tmp_path, out, z_min=0.5, z_max=1.5, spacing=0.5, delta=0.5, axis=Axis(2),
                   png=tmp_path / "m.png")
    with h5py.File(out) as h5:
        fz, fl = h5["phase_0/axial_flux"][...], h5["phase_0/angular_flux"][...]
    A = len(x) * dx**3 / 2.0        # lattice cross-section (lattice volume / length 2)
    np.testing.assert_allclose(fz, rho * U**2 * A, rtol=1e-12)
    assert fz[0] == pytest.approx(rho * U**2 * math.pi * R**2, rel=0.02)   # lattice error
    assert fl[1] == pytest.approx(rho * U * om * math.pi * R**4 / 2, rel=0.03)


def test_csd_peaks_within_resolution(synth, tmp_path):
    rng = np.random.default_rng(7)
    fs, T, f1, f2 = 200e3, 0.01, 4003.0, 7780.0     # 10 ms record: true resolution 100 Hz
    t = np.arange(0, T, 1 / fs)
    a = np.sin(2 * np.pi * f1 * t) + 0.5 * np.sin(2 * np.pi * f2 * t) + 0.3 * rng.standard_normal(len(t))
    b = np.sin(2 * np.pi * f1 * t + 1.0) + 0.5 * np.sin(2 * np.pi * f2 * t) + 0.3 * rng.standard_normal(len(t))
    f, P = csd(a, b, fs, 25.0)
    assert f[1] - f[0] <= 25.0
    pk, _ = peaks(f, P, prominence=0.2)
    assert abs(pk[0] - f1) < 25.0 and abs(pk[1] - f2) < 25.0
    with h5py.File(tmp_path / "probes.h5", "w") as h5:
        h5["time"] = t
        h5["x"] = np.zeros((2, 3))
        h5["v"] = np.stack([np.zeros((len(t), 2)), np.zeros((len(t), 2)), np.stack([a, b], 1)], -1)
    s = write_spectra(tmp_path, tmp_path / "sp.h5", df=25.0)
    assert abs(s["probe_peaks"]["0_1"][0] - f1) < 25.0
