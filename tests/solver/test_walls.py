"""Adami 2012 wall state (solver.terms.walls): the own-side restriction of thin walls."""

import numpy as np

from solver.kernels import get_kernel
from solver.terms.walls import make_wall_state


def _thin_wall(normals: bool):
    """2D, dx = h = 1: fluid A (p = 2) below a wall two rows thick, fluid B (p = 10)
    above it, so fluid on each face is within the support R = 3 of both wall rows."""
    xs = np.arange(20) + 0.5
    rows = {"A": np.arange(5) + 0.5, "W": np.array([5.5, 6.5]), "B": np.arange(5) + 7.5}
    x, kind, p, nrm = [], [], [], []
    for key, ys in rows.items():
        for y in ys:
            for xx in xs:
                x.append((xx, y))
                kind.append(1 if key == "W" else 0)
                p.append({"A": 2.0, "B": 10.0, "W": 0.0}[key])
                nrm.append((0.0, -1.0 if y == 5.5 else 1.0) if key == "W" and normals else (0.0, 0.0))
    x = np.array(x)
    n = len(x)
    kern = get_kernel("quintic")
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    adj = (d < kern.support) & ~np.eye(n, dtype=bool)
    count = adj.sum(1).astype(np.int64)
    nbr = np.full((n, count.max()), -1, np.int64)
    for i in range(n):
        nbr[i, : count[i]] = np.flatnonzero(adj[i])
    kind, p = np.array(kind, np.int8), np.array(p)
    rho, m, vol = np.ones(n), np.ones(n), np.ones(n)
    v, v_visc = np.zeros((n, 2)), np.zeros((n, 2))
    one = np.ones(1)
    make_wall_state(kern.id, 2)(x, v, rho, p, m, vol, kind, np.zeros(n, np.int8), np.array(nrm), nbr, count,
                            1.0, kern.norm(2, 1.0), np.array([20.0, 12.0]), np.zeros(2, np.bool_),
                            np.zeros(2), one, 100.0 * one, one, np.zeros(1), v_visc)
    centre = (x[:, 0] > 8) & (x[:, 0] < 12)
    return p[centre & (x[:, 1] == 5.5)], p[centre & (x[:, 1] == 6.5)]


def test_thin_wall_takes_the_pressure_of_its_own_face():
    low, high = _thin_wall(normals=True)
    np.testing.assert_allclose(low, 2.0, rtol=1e-14)
    np.testing.assert_allclose(high, 10.0, rtol=1e-14)


def test_without_normals_a_thin_wall_mixes_both_faces():
    # Adami's plain sum: each row carries a few % of the other face's pressure (2.25 and
    # 9.75 here), which for a liquid face beside a gas face is many times the gas's
    # pressure swing: what the own-side test is there to prevent
    low, high = _thin_wall(normals=False)
    assert np.all(low > 2.1) and np.all(high < 9.9)
