"""A scripted sequence of splits and merges with a known tree, activity map and q-spectrum."""

import math

import numpy as np
import pytest

from pipeline.post.droplets import droplet_tables
from pipeline.post.tree import activity_map, build_tree, q_spectrum, write_tree

DX = 1e-4


def _cube(n, corner, first_id):
    g = np.arange(n) * DX
    p = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) + corner
    return p, np.arange(first_id, first_id + len(p))


@pytest.fixture
def scripted_run(synth, tmp_path):
    """t0: A (ids 0..511, an 8^3 cube); t1: A -> B (ids 0..255) + C (256..511);
    t2: C -> D (256..383) + E (384..511); t3: B + D -> F. Pieces are re-assembled as
    4x8x8 / 2x8x8 slabs of the original ids; distances between pieces > 2 dx."""
    cube, ids = _cube(8, (0, 0, 0), 0)
    # ids ordered by x-slab: slab k holds x index k (meshgrid ij: x varies slowest)
    def piece(lo, hi, shift):
        sel = (ids >= lo) & (ids < hi)
        return cube[sel] + shift, ids[sel]

    A = piece(0, 512, (0, 0, 1e-3))
    B1, C1 = piece(0, 256, (0, 0, 1e-3)), piece(256, 512, (5 * DX, 0, 1e-3))
    D2, E2 = piece(256, 384, (5 * DX, 0, 2e-3)), piece(384, 512, (9 * DX, 0, 2e-3))
    B2 = piece(0, 256, (0, 0, 1e-3))
    # t3: B and D touch (B at x 0..3 dx, D shifted to start at x = 4 dx), E stays apart
    B3, D3, E3 = piece(0, 256, (0, 0, 3e-3)), piece(256, 384, (0, 0, 3e-3)), piece(384, 512, (30 * DX, 0, 3e-3))
    frames = [[A], [B1, C1], [B2, D2, E2], [B3, D3, E3]]
    for step, fr in enumerate(frames):
        x = np.concatenate([p for p, _ in fr])
        i = np.concatenate([k for _, k in fr])
        perm = np.random.default_rng(step).permutation(len(i))  # order must not matter
        synth.write_snapshot(tmp_path, step, 1e-4 * step, DX, x=x[perm], ids=i[perm], phase=1)
    return tmp_path


def test_scripted_tree(scripted_run):
    tables = list(droplet_tables(scripted_run, min_diameter=2.0))
    assert [len(t) for t in tables] == [1, 2, 3, 2]
    tr = build_tree(iter(tables))
    kinds = [(e["kind"], e["step"]) for e in tr.events]
    assert kinds == [("breakup", 1), ("breakup", 2), ("coalescence", 3)]
    # generations: A 0 | B 1, C 1 | B 1, D 2, E 2 | F = max(B 1, D 2) = 2, E 2
    assert tr.node_generation == [0, 1, 1, 1, 2, 2, 2, 2]
    qh = 0.5 ** (1 / 3)
    np.testing.assert_allclose(sorted(tr.q_breakup), [qh] * 4, rtol=1e-12)
    np.testing.assert_allclose(sorted(tr.q_coalescence), [1.5 ** (1 / 3), 3 ** (1 / 3)], rtol=1e-12)
    spec = q_spectrum(tr, np.array([0.1, 0.7, 0.9, 1.0, 1.2, 1.3, 1.5, 2.0]))
    w = np.diff(spec["edges"])
    np.testing.assert_allclose(spec["pdf_breakup"] * w * 6, [0, 4, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(spec["pdf_coalescence"] * w * 6, [0, 0, 0, 1, 0, 1, 0])
    # activity map: breakups at z = 1 mm (t1) and 2 mm (t2); z-bins of 1 mm, r up to 2 mm
    r_edges, z_edges = np.array([0.0, 2e-3]), np.array([0.5e-3, 1.5e-3, 2.5e-3, 3.5e-3])
    amap = activity_map(tr, r_edges, z_edges, dim=3)
    vol = math.pi * (2e-3) ** 2 * 1e-3
    np.testing.assert_allclose(amap[0], np.array([1, 1, 0]) / (vol * 3e-4))


def test_write_tree_graphml(scripted_run, tmp_path):
    nx = pytest.importorskip("networkx")  # only to read the GraphML back
    out = tmp_path / "tree.h5"
    s = write_tree(scripted_run, out, png=tmp_path / "tree.png")
    assert (s["n_breakup"], s["n_coalescence"], s["max_generation"]) == (2, 1, 2)
    g = nx.read_graphml(s["graphml"])
    assert g.number_of_nodes() == 8 and g.number_of_edges() == 8
    roots = [n for n in g if g.in_degree(n) == 0]
    assert len(roots) == 1 and g.nodes[roots[0]]["generation"] == 0
    assert max(d["generation"] for _, d in g.nodes(data=True)) == 2
