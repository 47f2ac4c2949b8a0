"""Offset shell thickness, lattice volumes/markers, packing quality (pipe of
radius 1 mm, length 2 mm, dx = 0.1 mm)."""

import numpy as np
import pytest

from pipeline.geometry.inside import contains, lattice_inside
from pipeline.geometry.lattice import PhaseSpec, build_lattice
from pipeline.geometry.offset import build_shell, check_shell
from solver.particles import Kind

DX = 1e-4
R = 3 * DX


@pytest.fixture(scope="module")
def shell(pipe):
    return build_shell(pipe, R)


@pytest.fixture(scope="module")
def lattice(pipe, shell):
    (sv, sf), _, _ = shell
    return build_lattice(pipe, sv[sf], DX, R, PhaseSpec(0, [(1, ((-1, -1, 1e-3), (1, 1, 1)))], [1.0, 1000.0]))


def test_shell_thickness(pipe, shell):
    (sv, sf), _, (dv, df) = shell
    rep = check_shell(pipe, sv[sf], dv[df], R, n_samples=400)
    assert rep.thickness_wall_min >= R
    assert rep.thickness_permeable_max == 0.0
    # volume: between the annuli of thickness R and of the inflated ball radius
    # R / cos^2(pi / 8) over the pipe + both buffers (L + 2R)
    r, L = 1e-3, 2e-3
    ann = lambda t: np.pi * ((r + t) ** 2 - r**2) * (L + 2 * R)
    assert ann(0.97 * R) < rep.volume_shell < ann(R / np.cos(np.pi / 8) ** 2)


@pytest.mark.parametrize("dx, tol", [(2e-4, 0.05), (1e-4, 0.02), (5e-5, 0.01)])
def test_lattice_volume_converges(pipe, dx, tol):
    lo = pipe.vertices.min(0)
    shape = np.ceil((pipe.vertices.max(0) - lo) / dx).astype(int) + 1
    n = len(lattice_inside(pipe.triangles, lo, dx, shape))
    assert n * dx**3 == pytest.approx(pipe.volume(), rel=tol)


def test_inside_matches_bruteforce(pipe):
    rng = np.random.default_rng(1)
    p = rng.uniform([-1.2e-3, -1.2e-3, -0.2e-3], [1.2e-3, 1.2e-3, 2.2e-3], size=(2000, 3))
    r = np.hypot(p[:, 0], p[:, 1])
    inside = contains(pipe.triangles, p)
    clear = (np.abs(r - 1e-3) > 2e-5) & (np.abs(p[:, 2] - 1e-3) < 0.99e-3)
    # polygon with 48 sections: inscribed radius 1e-3 cos(pi/48)
    assert np.array_equal(inside[clear & (r < 0.997e-3)], np.ones((clear & (r < 0.997e-3)).sum(), bool))
    assert not inside[clear & (r > 1e-3)].any()


def test_lattice_kinds_markers_buffers(pipe, lattice):
    ps = lattice.particles
    c = lattice.counts
    assert c["fluid"] * DX**3 == pytest.approx(pipe.volume(), rel=0.03)
    n, g = ps.extra["normal"], ps.extra["group"]
    for grp, inward in ((1, [0, 0, 1]), (2, [0, 0, -1])):
        for kind in (Kind.MARKER, Kind.BUFFER):
            sel = (g == grp) & (ps.kind == kind)
            assert sel.sum() > 0
            assert np.allclose(n[sel], inward)           # normals point into the domain
        m = (g == grp) & (ps.kind == Kind.MARKER)
        z_plane = 0.0 if grp == 1 else 2e-3
        assert np.allclose(ps.x[m, 2], z_plane)
        b = (g == grp) & (ps.kind == Kind.BUFFER)
        depth = np.abs(ps.x[b, 2] - z_plane)
        assert depth.max() < R and depth.min() > 0       # buffer layers of thickness R behind
        # buffers are outside the fluid, on the outward side
        assert not contains(pipe.triangles, ps.x[b]).any()
    w = ps.kind == Kind.WALL
    assert np.all(g[w] == 3)
    r = np.hypot(ps.x[w, 0], ps.x[w, 1])
    inside_tube = (ps.x[w, 2] > 0) & (ps.x[w, 2] < 2e-3)
    # wall normals point to the axis (into the fluid)
    radial = -ps.x[w][inside_tube, :2] / r[inside_tube, None]
    assert np.all(np.einsum("ij,ij->i", n[w][inside_tube, :2], radial) > 0.9)
    # phase by region: liquid for z > 1 mm
    f = ps.kind == Kind.FLUID
    assert np.all(ps.phase[f & (ps.x[:, 2] > 1e-3)] == 1) and np.all(ps.phase[f & (ps.x[:, 2] < 1e-3)] == 0)
    assert np.allclose(ps.m[f & (ps.phase == 1)], 1000.0 * DX**3)


def test_lattice_file_roundtrip(lattice, tmp_path):
    from solver.io import read_snapshot, write_snapshot
    ps = lattice.particles
    write_snapshot(tmp_path / "p.h5", ps, time=0.0, step=0, dx=DX, extra_fields=("group", "normal"))
    back, attrs = read_snapshot(tmp_path / "p.h5")
    assert back.n == ps.n and np.array_equal(back.extra["group"], ps.extra["group"])
    assert back.extra["normal"].shape == (ps.n, 3)


def test_packing_improves_surface_alias_no_escape(pipe, shell, lattice):
    from pipeline.geometry.packing import pack
    (sv, sf), _, _ = shell
    out1, rep = pack(lattice.particles, pipe, sv[sf], dx=DX, h=DX, R=R, max_iter=60)
    b, a = rep.before, rep.after
    assert a["escaped"] == {"fluid": 0, "wall": 0}
    for layer in ("first_wall_layer", "first_fluid_layer"):
        assert a[layer]["surface_dist_minus_half_dx_rms"] < 0.75 * b[layer]["surface_dist_minus_half_dx_rms"]
        assert a[layer]["surface_dist_min"] >= 0.5 - 1e-9      # nobody closer than dx/2 to the CAD wall
    assert a["near_wall_fluid"]["kernel_sum_dev_max"] < 5e-2
    # deterministic
    out2, rep2 = pack(lattice.particles, pipe, sv[sf], dx=DX, h=DX, R=R, max_iter=60)
    assert np.array_equal(out1.x, out2.x)
