"""FTLE (eq 11): affine flows exactly, Shadden's double gyre against a grid-based
finite-difference FTLE of the same flow (validation-data.md section 2)."""

import numpy as np
import pytest

from pipeline.post.ftle import ftle_from_positions, write_ftle
import h5py

A, EPS, OM = 0.1, 0.25, 2 * np.pi / 10


def gyre_velocity(p, t):
    x, y = p[:, 0], p[:, 1]
    a, b = EPS * np.sin(OM * t), 1 - 2 * EPS * np.sin(OM * t)
    f, dfdx = a * x**2 + b * x, 2 * a * x + b
    return np.stack([-np.pi * A * np.sin(np.pi * f) * np.cos(np.pi * y),
                     np.pi * A * np.cos(np.pi * f) * np.sin(np.pi * y) * dfdx], 1)


def advect(p, t0, T, n):
    h, t = T / n, t0
    for _ in range(n):
        k1 = gyre_velocity(p, t)
        k2 = gyre_velocity(p + 0.5 * h * k1, t + 0.5 * h)
        k3 = gyre_velocity(p + 0.5 * h * k2, t + 0.5 * h)
        k4 = gyre_velocity(p + h * k3, t + h)
        p, t = p + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
    return p


def fd_ftle(p, t0, T, n, delta=1e-6):
    """Reference: central finite differences of the flow map with a tiny step."""
    cols = []
    for k in range(2):
        e = np.zeros(2)
        e[k] = delta
        cols.append((advect(p + e, t0, T, n) - advect(p - e, t0, T, n)) / (2 * delta))
    F = np.stack(cols, -1)  # F[:, i, k] = d phi_i / d X_k
    C = np.einsum("nki,nkj->nij", F, F)
    return np.log(np.sqrt(np.linalg.eigvalsh(C)[:, -1])) / abs(T)


@pytest.mark.parametrize("dim", [2, 3])
def test_uniform_flow_zero_and_saddle_exact(dim):
    rng = np.random.default_rng(dim)
    X = rng.random((2000, dim))
    r = 0.25 if dim == 3 else 0.08
    lam = ftle_from_positions(X, X + np.arange(1, dim + 1), 0.3, r)
    assert np.isfinite(lam).all() and np.abs(lam).max() < 1e-12
    # saddle x' = a x, y' = -b y: forward FTLE a, backward b (stored earlier positions)
    a, b, T = 2.0, 0.5, 0.7
    s = np.ones(dim)
    s[0], s[1] = np.exp(a * T), np.exp(-b * T)
    np.testing.assert_allclose(ftle_from_positions(X, X * s, T, r), a, rtol=1e-10)
    np.testing.assert_allclose(ftle_from_positions(X, X / s, -T, r), b, rtol=1e-10)


def test_double_gyre_matches_grid_fd(synth, tmp_path):
    dx, T, n = 1 / 64, 10.0, 400
    X = synth.lattice((0, 0), (2, 1), dx)
    Xt = advect(X, 0.0, T, n)
    ref = fd_ftle(X, 0.0, T, n)
    # through the run directory, with the second snapshot stored in another order
    perm = np.random.default_rng(3).permutation(len(X))
    synth.write_snapshot(tmp_path, 0, 0.0, dx, x=X)
    synth.write_snapshot(tmp_path, 1, T, dx, x=Xt[perm], ids=perm)
    out = tmp_path / "ftle.h5"
    write_ftle(tmp_path, out, t0=0.0, window=T, png=tmp_path / "ftle.png")
    with h5py.File(out) as h5:
        ids, lam, x0 = h5["id"][...], h5["ftle"][...], h5["x0"][...]
        assert h5["plane/ftle"].shape == (128, 64)
    np.testing.assert_allclose(x0, X[ids])
    ref = ref[ids]
    inner = np.all((x0 > 1.5 * dx) & (x0 < [2 - 1.5 * dx, 1 - 1.5 * dx]), axis=1)
    assert np.isfinite(lam[inner]).all()
    smooth = inner & (ref < np.quantile(ref, 0.5))
    err = np.abs(lam - ref)[smooth]
    assert np.median(err) < 0.02 * ref.max()      # measured ~0.004 max(ref)
    assert np.corrcoef(lam[inner], ref[inner])[0, 1] > 0.9
    # ridge location: the top 5 % of the reference lie on high particle FTLE
    ridge = inner & (ref > np.quantile(ref[inner], 0.95))
    assert np.median(lam[ridge]) > np.quantile(lam[inner], 0.85)
    # backward from the later snapshot: uniform-time reversal finds the same run
    write_ftle(tmp_path, tmp_path / "b.h5", t0=T, window=T, backward=True)
    with h5py.File(tmp_path / "b.h5") as h5:
        assert h5.attrs["dt"] == -T and np.isfinite(h5["ftle"][...]).mean() > 0.95
