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


def test_fluid_that_went_through_a_wall_is_found_and_a_splash_is_not():
    """2D: fluid above a 3-layer wall (normals +y). A fluid particle below the wall, with
    no fluid neighbour, has gone through it; a lone particle above the fluid (a splash,
    no fluid neighbour either) is in front of the wall and stays."""
    from solver.neighbours import Box, build_neighbour_list
    from solver.terms.walls import escaped_through_walls
    dx = 0.1
    gx, gy = np.meshgrid(np.arange(20) * dx, np.arange(-3, 5) * dx + 0.5 * dx, indexing="ij")
    x = np.column_stack([gx.ravel(), gy.ravel()])
    kind = np.where(x[:, 1] < 0, 1, 0).astype(np.int8)
    lone_below = [1.0, -0.4]  # below the third wall layer (y = -0.25), 0.45 from the fluid
    lone_above = [1.0, 1.2]    # 0.45 above the top fluid row (y = 0.45): no fluid within 3 dx
    x = np.vstack([x, lone_below, lone_above])
    kind = np.concatenate([kind, [0, 0]]).astype(np.int8)
    nrm = np.where(kind[:, None] == 1, np.array([0.0, 1.0]), 0.0)
    box = Box.make([0.0, -1.0], [2.0, 2.0], [True, False])
    nl = build_neighbour_list(x, box, 3 * dx, 40)
    out = np.zeros(len(x), np.bool_)
    escaped_through_walls(x, kind, nrm, nl.nbr, nl.count, len(x), 3 * dx, box.length, box.periodic, out)
    assert out[-2] and not out[-1]
    assert out.sum() == 1



def test_fluid_through_a_wall_beside_a_patch_end_is_found():
    """2D: the wall patch ends at x = 1 (an outlet plane, buffers beyond it), while the
    wall layers go on beside the buffers with normals towards the patch's end edge, as the
    lattice's nearest wall face gives them. A fluid particle through the wall below the
    edge is in front of some of those tilted normals; it is still found (the tiny nozzle's
    cavity beside its outlet)."""
    from solver.neighbours import Box, build_neighbour_list
    from solver.terms.walls import escaped_through_walls
    dx = 0.1
    gx, gy = np.meshgrid(np.arange(20) * dx + 0.5 * dx, np.arange(-3, 5) * dx + 0.5 * dx,
                         indexing="ij")
    x = np.column_stack([gx.ravel(), gy.ravel()])
    wall = x[:, 1] < 0
    kind = np.where(wall, 1, np.where(x[:, 0] < 1.0, 0, 2)).astype(np.int8)
    edge = np.array([1.0, 0.0])
    to_edge = edge - x
    nrm = np.where(x[:, [0]] < 1.0, np.array([0.0, 1.0]),
                   to_edge / np.linalg.norm(to_edge, axis=1)[:, None])
    nrm[~wall] = 0.0
    lone = np.array([1.0, -0.35])  # below the wall at the edge, 0.4 from the nearest fluid
    x = np.vstack([x, lone])
    kind = np.append(kind, 0).astype(np.int8)
    nrm = np.vstack([nrm, [0.0, 0.0]])
    box = Box.make([0.0, -1.0], [2.0, 2.0], [False, False])
    nl = build_neighbour_list(x, box, 3 * dx, 40)
    near = nl.nbr[-1, :nl.count[-1]]
    walls = near[kind[near] == 1]
    assert np.any(((lone - x[walls]) * nrm[walls]).sum(axis=1) >= 0.0)  # some see it in front
    out = np.zeros(len(x), np.bool_)
    escaped_through_walls(x, kind, nrm, nl.nbr, nl.count, len(x), 3 * dx, box.length, box.periodic, out)
    assert out[-1] and out.sum() == 1
