import math

import numpy as np
import pytest

from solver.kernels import QUINTIC_NORM, get_kernel, quintic_dw, quintic_w, quintic_w_dw

# validation-data 0.1: dx^d sum W on a perfect lattice (self included), neighbours r < 3h
LATTICE_SUMS = {(2, 1.0): (1.000063, 24), (2, 1.2): (0.999944, 36), (2, 1.5): (1.000155, 68),
                (3, 1.0): (0.999980, 92), (3, 1.3): (0.999876, 250)}


def lattice(dim, n):
    g = np.arange(-n, n + 1, dtype=float)
    return np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)


@pytest.mark.parametrize("dim,hdx", list(LATTICE_SUMS))
def test_lattice_kernel_sum_matches_reference(dim, hdx):
    pts = lattice(dim, 6)
    r = np.linalg.norm(pts, axis=1)
    norm = QUINTIC_NORM[dim] / hdx**dim
    s = sum(quintic_w(float(ri), hdx, norm) for ri in r)
    want, nnb = LATTICE_SUMS[(dim, hdx)]
    assert s == pytest.approx(want, abs=1e-6)
    assert int((r < 3 * hdx).sum()) - 1 == nnb


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_normalisation_integral_is_one(dim):
    h = 0.7
    norm = QUINTIC_NORM[dim] / h**dim
    r = np.linspace(0, 3 * h, 20001)
    w = np.array([quintic_w(float(x), h, norm) for x in r])
    shell = {1: 2.0 * np.ones_like(r), 2: 2 * math.pi * r, 3: 4 * math.pi * r**2}[dim]
    assert np.trapezoid(w * shell, r) == pytest.approx(1.0, rel=1e-6)


def test_gradient_is_derivative_and_vanishes_at_support():
    h, norm = 1.3, QUINTIC_NORM[3] / 1.3**3
    for r in np.linspace(0.05, 3.85, 40):
        e = 1e-6
        fd = (quintic_w(r + e, h, norm) - quintic_w(r - e, h, norm)) / (2 * e)
        assert quintic_dw(r, h, norm) == pytest.approx(fd, rel=1e-5, abs=1e-9)
        assert quintic_dw(r, h, norm) <= 0.0
    assert quintic_w(3 * h, h, norm) == 0.0 and quintic_dw(3 * h, h, norm) == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_lattice_gradient_sums(dim):
    """validation-data 0.2 on a unit lattice (V = 1): sum_b grad_a W_ab = 0 and
    sum_b (x_a - x_b) (x) grad_a W_ab = -I, with grad_a W_ab = (x_a - x_b) W'(r) / r."""
    pts = lattice(dim, 5)
    h, norm = 1.0, QUINTIC_NORM[dim]
    g = np.zeros(dim)
    M = np.zeros((dim, dim))
    for d in pts:  # d = x_a - x_b with x_a at the origin
        r = np.linalg.norm(d)
        if r == 0:
            continue
        gw = quintic_dw(r, h, norm) / r * d
        g += gw
        M += np.outer(d, gw)
    assert np.abs(g).max() < 1e-12
    assert np.allclose(-M, np.eye(dim), atol=2e-3)  # the lattice's own error, as 0.1


def test_unknown_kernel_refused():
    with pytest.raises(ValueError, match="unknown kernel"):
        get_kernel("gaussian")


def test_fused_w_dw_equals_the_two_functions():
    """quintic_w_dw (the shifting force pass) is W and dW/dr of the separate functions,
    in every branch of the spline and beyond the support."""
    h, norm = 0.9, QUINTIC_NORM[2] / 0.9**2
    for r in np.linspace(0.0, 3.3 * h, 397):
        w, dw = quintic_w_dw(float(r), h, norm)
        assert w == pytest.approx(quintic_w(float(r), h, norm), rel=1e-13, abs=1e-16)
        assert dw == pytest.approx(quintic_dw(float(r), h, norm), rel=1e-13, abs=1e-16)
