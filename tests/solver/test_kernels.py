import math

import numpy as np
import pytest

from solver.kernels import QUINTIC_NORM, get_kernel, kernel_w_dw, quintic_w

KERNEL_DIMS = [("quintic", 1), ("quintic", 2), ("quintic", 3), ("wendland_c2", 2), ("wendland_c2", 3)]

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


@pytest.mark.parametrize("name,dim", KERNEL_DIMS)
def test_normalisation_integral_is_one(name, dim):
    k, h = get_kernel(name), 0.7
    norm = k.norm(dim, h)
    r = np.linspace(0, k.support * h, 20001)
    w = np.array([k.w(float(x), h, norm) for x in r])
    shell = {1: 2.0 * np.ones_like(r), 2: 2 * math.pi * r, 3: 4 * math.pi * r**2}[dim]
    assert np.trapezoid(w * shell, r) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("name", ["quintic", "wendland_c2"])
def test_gradient_is_derivative_and_vanishes_at_support(name):
    k, h = get_kernel(name), 1.3
    norm = k.norm(3, h)
    R = k.support * h
    for r in np.linspace(0.05, R - 0.05, 40):
        e = 1e-6
        fd = (k.w(r + e, h, norm) - k.w(r - e, h, norm)) / (2 * e)
        assert k.dw(r, h, norm) == pytest.approx(fd, rel=1e-5, abs=1e-9)
        assert k.dw(r, h, norm) <= 0.0
    assert k.w(R, h, norm) == 0.0 and k.dw(R, h, norm) == 0.0
    assert k.w(R * 1.1, h, norm) == 0.0 and k.dw(R * 1.1, h, norm) == 0.0


def test_wendland_has_no_1d_form():
    with pytest.raises(ValueError, match="no 1D form"):
        get_kernel("wendland_c2").norm(1, 1.0)


@pytest.mark.parametrize("name,dim,h", [("quintic", 2, 1.0), ("quintic", 3, 1.0),
                                        ("wendland_c2", 2, 2.0), ("wendland_c2", 3, 2.0)])
def test_lattice_gradient_sums(name, dim, h):
    """validation-data 0.2 on a unit lattice (V = 1): sum_b grad_a W_ab = 0 and
    sum_b (x_a - x_b) (x) grad_a W_ab = -I, with grad_a W_ab = (x_a - x_b) W'(r) / r."""
    k = get_kernel(name)
    pts = lattice(dim, 5)
    norm = k.norm(dim, h)
    g = np.zeros(dim)
    M = np.zeros((dim, dim))
    for d in pts:  # d = x_a - x_b with x_a at the origin
        r = np.linalg.norm(d)
        if r == 0:
            continue
        gw = k.dw(r, h, norm) / r * d
        g += gw
        M += np.outer(d, gw)
    assert np.abs(g).max() < 1e-12
    assert np.allclose(-M, np.eye(dim), atol=2e-3)  # the lattice's own error, as 0.1


def test_unknown_kernel_refused():
    with pytest.raises(ValueError, match="unknown kernel"):
        get_kernel("gaussian")


@pytest.mark.parametrize("name", ["quintic", "wendland_c2"])
def test_fused_w_dw_equals_the_two_functions(name):
    """kernel_w_dw (the shifting force pass) is W and dW/dr of the separate functions,
    in every branch of the kernel and beyond the support."""
    k, h = get_kernel(name), 0.9
    norm = k.norm(2, h)
    for r in np.linspace(0.0, 1.1 * k.support * h, 397):
        w, dw = kernel_w_dw(k.id, float(r), h, norm)
        assert w == pytest.approx(k.w(float(r), h, norm), rel=1e-13, abs=1e-16)
        assert dw == pytest.approx(k.dw(float(r), h, norm), rel=1e-13, abs=1e-16)
