import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from solver.neighbours import Box, brute_force_pairs, build_neighbour_list, cell_order


def pairs_of(nl):
    return {(i, int(j)) for i in range(len(nl.count)) for j in nl.nbr[i, :nl.count[i]]}


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 120), dim=st.sampled_from([2, 3]),
       per=st.lists(st.booleans(), min_size=3, max_size=3), seed=st.integers(0, 10**6),
       radius=st.floats(0.05, 0.3), images=st.booleans())
def test_cell_list_equals_brute_force(n, dim, per, seed, radius, images):
    rng = np.random.default_rng(seed)
    box = Box.make([0.0] * dim, [1.0] * dim, per[:dim])
    if any(per[:dim]) and radius > 1 / 3:
        return
    x = rng.uniform(0, 1, (n, dim))
    # non-periodic axes may hold particles outside the box (outflow, walls)
    free = ~box.periodic
    x[:, free] = rng.uniform(-0.3, 1.3, (n, int(free.sum())))
    if images:  # periodic axes: any image of a position is the same particle
        x[:, box.periodic] += rng.integers(-1, 2, (n, int(box.periodic.sum())))
    nl = build_neighbour_list(x, box, radius, capacity=4)  # tiny capacity: must grow, not truncate
    assert pairs_of(nl) == brute_force_pairs(x, box, radius)


@settings(max_examples=15, deadline=None)
@given(n=st.integers(2, 120), dim=st.sampled_from([2, 3]), seed=st.integers(0, 10**6))
def test_passive_particles_and_rows_beyond_n_rows(n, dim, seed):
    """Passive particles (markers) have neighbours but are nobody's; rows from n_rows
    on (MPI halo rows) are neighbours only."""
    rng = np.random.default_rng(seed)
    box = Box.make([0.0] * dim, [1.0] * dim, [True] + [False] * (dim - 1))
    x = rng.uniform(0, 1, (n, dim))
    passive = rng.uniform(size=n) < 0.3
    n_rows = int(rng.integers(1, n + 1))
    nl = build_neighbour_list(x, box, 0.25, capacity=4, passive=passive, n_rows=n_rows)
    want = {(i, j) for i, j in brute_force_pairs(x, box, 0.25) if i < n_rows and not passive[j]}
    assert pairs_of(nl) == want
    assert (nl.count[n_rows:] == 0).all()


def test_periodic_images_found_across_the_boundary():
    box = Box.make([0, 0], [1, 1], [True, True])
    x = np.array([[0.01, 0.5], [0.99, 0.5], [0.5, 0.995], [0.5, 0.005]])
    nl = build_neighbour_list(x, box, 0.05, 8)
    assert pairs_of(nl) == {(0, 1), (1, 0), (2, 3), (3, 2)}


def test_periodic_axis_too_short_is_refused():
    box = Box.make([0, 0], [1, 0.1], [True, True])
    with pytest.raises(ValueError, match="shorter than 3 kernel radii"):
        build_neighbour_list(np.zeros((1, 2)), box, 0.05, 8)


def test_cell_order_is_a_permutation_grouping_cells(rng):
    box = Box.make([0, 0], [1, 1], [False, False])
    x = rng.uniform(0, 1, (500, 2))
    order = cell_order(x, box, 0.1)
    assert sorted(order.tolist()) == list(range(500))
    cells = (np.floor(x[order] / 0.1).astype(int) @ np.array([10, 1]))
    assert np.all(np.diff(cells) >= 0)


def test_escaped_particles_are_found_and_keep_the_grid_bounded(rng):
    # a diverging run flings particles far out: the grid stays the box + 2 R, the
    # escaped ones share edge cells and their pairs are still exact
    box = Box.make([0, 0, 0], [1, 1, 1], [False, False, True])
    x = rng.uniform(0, 1, (300, 3))
    x[:20, :2] = rng.uniform(-1e3, 1e3, (20, 2))
    x[1] = x[0] + 0.05
    nl = build_neighbour_list(x, box, 0.2, 8)
    assert pairs_of(nl) == brute_force_pairs(x, box, 0.2)
    from solver.neighbours import CellGrid
    assert np.all(CellGrid.fit(x, box, 0.2, 2).ncell <= (1.0 + 4 * 0.2) / 0.1)


@settings(max_examples=15, deadline=None)
@given(n=st.integers(2, 300), seed=st.integers(0, 10_000), radius=st.floats(0.05, 0.6))
def test_sorted_cells_runs_hold_every_neighbour(n, seed, radius):
    """SortedCells + stencil_runs (the packing's walk without a stored list): the runs of
    each particle hold every particle within the radius (brute force), and no slot twice;
    also after the particles moved and the list was refreshed in place (the packing's
    iterations), some of them beyond the extent the grid was built for."""
    from solver.neighbours import SortedCells
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, (n, 3)) * [1.0, 0.7, 1.3]
    cells = SortedCells.build(x, radius)
    _check_runs(cells, x, radius)
    x = x + rng.normal(0.0, 0.3 * radius, x.shape)
    cells.refresh(x)
    _check_runs(cells, x, radius)


def _check_runs(cells, x, radius):
    from solver.neighbours import FAR, stencil_runs
    n = len(x)
    g = cells.grid
    slot_of = {tuple(p): s for s, p in enumerate(cells.xs[:, :n].T)}
    assert len(slot_of) == n
    assert (cells.xs[:, n:] == FAR).all()  # the padding a rounded-up scan reads
    lo, hi = x.min(0) - 1.0, x.max(0) + 1.0
    want = brute_force_pairs(x, Box.make(lo, hi, [False] * 3), radius)
    runs = np.empty(((2 * cells.reach + 1) ** 2, 2), np.int64)
    for i in range(n):
        k = stencil_runs(cells.coord[i], cells.u[i], g.cell_size, g.ncell, cells.start, radius**2,
                         cells.reach, runs)
        slots = np.concatenate([np.arange(a, b) for a, b in runs[:k]]) if k else np.empty(0, int)
        assert len(set(slots.tolist())) == len(slots)
        got = {j for j in range(n) if slot_of[tuple(x[j])] in set(slots.tolist()) and j != i
               and np.linalg.norm(x[j] - x[i]) < radius}
        assert got == {b for a, b in want if a == i}
