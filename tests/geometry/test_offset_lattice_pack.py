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


#: the packings below take the members by distance unless a test asks for the dithered
#: ones (pack's default since 2026-12-25): the rules they measure were built and measured
#: on those, and the dithered members' tests compare against them
BY_DISTANCE = {"members": False}


def _pack(pipe, shell, lattice, **kw):
    from pipeline.geometry.packing import pack
    (sv, sf), _, _ = shell
    return pack(lattice.particles, pipe, sv[sf], dx=DX, h=DX, R=R, **(BY_DISTANCE | kw))


def _pack_variants(mesh, *variants):
    """Pack reports of one gas-only lattice of ``mesh``, one per keyword set."""
    from pipeline.geometry.packing import pack
    (sv, sf), _, _ = build_shell(mesh, R)
    lat = build_lattice(mesh, sv[sf], DX, R, PhaseSpec(0, [], [1.0]))
    return [pack(lat.particles, mesh, sv[sf], dx=DX, h=DX, R=R, max_iter=600, **(BY_DISTANCE | kw))[1]
            for kw in variants]


@pytest.fixture(scope="module")
def packed(pipe, shell, lattice):
    return _pack(pipe, shell, lattice, max_iter=600)


def test_packing_removes_surface_alias_no_escape(packed):
    out, rep = packed
    b, a = rep.before, rep.after
    assert b["escaped"] == a["escaped"] == {"fluid": 0, "wall": 0}
    assert rep.converged and rep.iterations < 600
    assert [e["phase"] for e in rep.residual_history].count("pinned") < rep.iterations
    for layer, tol in (("first_wall_layer", 0.05), ("first_fluid_layer", 0.1)):
        # the lattice staircase: first layers spread over (0, dx) from the CAD wall
        assert b[layer]["surface_dist_minus_half_dx_rms"] > 0.2
        # packed: near the surface offset by dx/2 (target for the wall particles: RMS <
        # 0.05 dx, validation-data 3.5; measured 0.031 wall, 0.054 fluid: with the dithered
        # sides the fluid layer has its volume's count and its spring no longer holds it
        # pressed onto the offset, as the lattice's excess fluid did: 0.044 and 1e-3)
        assert a[layer]["surface_dist_minus_half_dx_rms"] < tol
        assert a[layer]["surface_dist_min"] >= 0.5 - 1e-6
    # the lattice (fluid + wall lattices are one lattice) has the exact kernel sum; the
    # packed layers on this 10-dx pipe at h = dx (measured max in 134 iterations: 4.1e-3
    # in the fluid beyond R, 4.8e-3 near-wall fluid, 5.3e-3 wall layer, 9.2e-3 within R +
    # 2 dx of the inlet and outlet, beside their lattice buffers; targets 5e-3 and 1e-2
    # near the wall, validation-data 3.5; with the band R instead of R + dx, before
    # 2026-12-22: 5.8e-3 / 5.0e-3 / 5.1e-3 / 9.1e-3); with that zone frozen (before 2026-12-17)
    # 6.7e-3 / 4.9e-3 / 6.4e-3 away from it; without the dithered sides 8.7e-3 / 9.7e-3
    # / 3.8e-3 in 210 iterations; the pinned layer alone (phase 1 only) left 1.2e-2 /
    # 1.7e-2 / 1.1e-2
    assert b["near_wall_fluid"]["kernel_sum_dev_max"] < 1e-9
    for g in ("interior", "near_wall_fluid", "first_wall_layer", "near_permeable"):
        assert a[g]["kernel_sum_dev_max"] < 1e-2, g
    assert a["near_wall_fluid"]["residual_rms"] < 1e-2
    # where each group's largest deviation sits: in that group's distance range
    assert a["interior"]["kernel_sum_dev_max_wall_dist_dx"] > R / DX
    assert a["near_wall_fluid"]["kernel_sum_dev_max_wall_dist_dx"] <= R / DX
    assert a["first_wall_layer"]["kernel_sum_dev_max_wall_dist_dx"] < 1.0
    assert all(len(a[g]["kernel_sum_dev_max_at"]) == 3 for g in ("interior", "near_wall_fluid"))


def test_packing_phases_end_by_their_rules(packed):
    # each phase ends by a rule of pack(): the RMS displacement below its tolerance, or
    # the residual fallen by less than stall = 2 % over the phase's last 20 iterations
    _, rep = packed
    h = rep.residual_history
    res = np.array([e["residual_rms"] for e in h])
    rel = next(i for i, e in enumerate(h) if e["phase"] == "released")   # first released row
    ends = {"pinned": (rel - 1, 0, 1e-3), "released": (len(h) - 1, rel, 5e-4)}
    stalled = {}
    for phase, (i, first, tol) in ends.items():
        stalled[phase] = i - first >= 20 and res[i] > 0.98 * res[i - 20]
        assert h[i]["rms_step_dx"] < tol or stalled[phase], phase
        # and not earlier: no row of the phase before its end met a rule
        for j in range(first, i):
            assert h[j]["rms_step_dx"] >= tol and not (j - first >= 20 and res[j] > 0.98 * res[j - 20]), (phase, j)
    # on this pipe the displacement alone would not have ended the released phase yet
    assert stalled["released"]


def test_packing_dithers_the_layer_sides(pipe, packed, lattice):
    # the lattice cut gives the fluid next to the pipe wall a count per area off by up
    # to half a layer; error diffusion of the cube fractions moves layer particles
    # across the wall, so that the layer's fluid count matches its fluid volume
    out, rep = packed
    sd = rep.sides
    assert sd["fluid_to_wall"] > 0 and sd["wall_to_fluid"] > 0
    assert abs(sd["fluid_count_minus_volume_dithered"]) <= 0.5 < abs(sd["fluid_count_minus_volume_lattice"])
    lat = lattice.particles
    assert np.array_equal(out.id, lat.id)
    fl, fl0 = out.kind == Kind.FLUID, lat.kind == Kind.FLUID
    assert fl.sum() - fl0.sum() == sd["wall_to_fluid"] - sd["fluid_to_wall"]
    # and the whole fluid volume with it: count x dx^3 against the CAD volume
    v = lattice.volumes["fluid_mesh"]
    # (measured +0.044 % against the lattice's +0.87 %)
    assert abs(fl.sum() * DX**3 / v - 1) < 0.2 * abs(lattice.volumes["fluid_lattice"] / v - 1)
    # new fluid particles take the phase and mass of their region; new wall particles
    # a wall patch and a unit normal into the fluid
    new_f, new_w = fl & ~fl0, ~fl & fl0 & (out.kind == Kind.WALL)
    z = out.x[:, 2]
    assert np.all(out.phase[new_f & (z > 1.1e-3)] == 1) and np.all(out.phase[new_f & (z < 0.9e-3)] == 0)
    assert np.allclose(out.m[new_f], out.rho[new_f] * DX**3)
    assert np.all(out.extra["group"][new_w] > 0)
    assert np.allclose(np.linalg.norm(out.extra["normal"][new_w], axis=1), 1.0)
    # no two particles at one place (a jump lands beside its mirror point)
    from scipy.spatial import cKDTree
    moved = np.linalg.norm(out.x - lat.x, axis=1) > 0
    assert cKDTree(out.x).query(out.x[moved], k=2)[0][:, 1].min() > 0.3 * DX


def test_packing_beside_permeable_patches(pipe, packed, lattice):
    # the fluid and wall up to the inlet and outlet are packed too, but stay on their
    # side of the patch planes (z = 0 and 2 mm), at >= half their lattice distance (or
    # of their landing point's, >= dx/2, for those that changed sides); the markers, the
    # buffers and the wall beside the buffers (beyond the planes) keep the lattice,
    # since the inflow copies the buffers upstream
    out, rep = packed
    lat = lattice.particles
    z0, z = lat.x[:, 2], out.x[:, 2]
    moved = np.linalg.norm(out.x - lat.x, axis=1) > 0
    inside = (z0 > 0) & (z0 < 2e-3)
    for kind in (Kind.FLUID, Kind.WALL):
        near = inside & (out.kind == kind) & (np.minimum(z0, 2e-3 - z0) < DX)
        assert moved[near].sum() > 0.5 * near.sum(), kind
    gap0, gap = np.minimum(z0, 2e-3 - z0), np.minimum(z, 2e-3 - z)
    kept = inside & (out.kind == lat.kind)
    assert np.all(gap[kept] >= 0.5 * gap0[kept] - 1e-12)
    assert np.all(gap[inside] >= 0.25 * DX - 1e-12)
    assert not moved[~inside].any()
    assert np.array_equal(out.kind[~inside], lat.kind[~inside])
    # that zone's own quality group: its layers off the staircase as the rest
    b, a = rep.before["near_permeable"], rep.after["near_permeable"]
    assert b["surface_dist_minus_half_dx_rms"] > 0.2 > 2 * a["surface_dist_minus_half_dx_rms"]
    assert a["surface_dist_min"] >= 0.5 - 1e-6


def test_packing_released_layer_floor(pipe, shell, lattice, packed):
    # floor 0.5: the released layers free between dx/4 and dx/2 from the surface, so a
    # layer holding more or less than one layer's worth of particles per area settles
    # at its own offset (module docstring). Measured on this pipe (default in
    # brackets): 130 iterations (128), kernel-sum max interior 3.6e-3 (5.8e-3), near
    # wall 2.3e-3 (5.0e-3), wall layer 6.2e-3 (5.1e-3), beside the patches 8.2e-3
    # (9.1e-3); the wall layer 0.044 dx RMS from its offset (0.031)
    _, rep = _pack(pipe, shell, lattice, max_iter=600, floor=0.5, pull=0.03)
    a, d = rep.after, packed[1].after
    assert rep.converged and a["escaped"] == {"fluid": 0, "wall": 0}
    for g in ("interior", "near_wall_fluid"):
        assert a[g]["kernel_sum_dev_max"] < 0.8 * d[g]["kernel_sum_dev_max"], g
    for g in ("interior", "near_wall_fluid", "first_wall_layer", "near_permeable"):
        assert a[g]["kernel_sum_dev_max"] < 1e-2, g
    for layer in ("first_wall_layer", "first_fluid_layer"):
        assert a[layer]["surface_dist_min"] >= 0.25 - 1e-6
        assert a[layer]["surface_dist_minus_half_dx_rms"] < 0.1


def test_packing_thin_wall_layers_settle(coax):
    # a tube wall 1.8 dx thick with fluid on both faces (core r < 0.8 mm, annulus 0.98 -
    # 1.5 mm): its lattice holds 1.8 layers per area, two layers at dx/2 from their faces
    # are 0.8 dx apart and their kernel sums high. The layers on both faces of a wall
    # thinner than 2.5 dx are released free (pull_thin 0) down to dx/4 (floor_thin 0.5).
    # Measured (held on the spring like the others, floor_thin 1, pull_thin 0.1): 149
    # (117) iterations, kernel-sum max interior 3.9e-3 (1.3e-2), near wall 8.3e-3
    # (1.6e-2), wall layer 8.0e-3 (3.7e-2), beside the patches 9.8e-3 (3.8e-2); the
    # layers 0.073 dx RMS from dx/2 (0.028): a 1.8-dx wall's two layers spread the
    # volume evenly at 0.45 dx. (Band R, before 2026-12-22: 5.2e-3 (1.5e-2), 7.2e-3
    # (1.7e-2), 8.1e-3 (3.8e-2), 9.7e-3 (3.9e-2).)
    reps = _pack_variants(coax, {}, {"floor_thin": 1.0, "pull_thin": 0.1})
    a, held = reps[0].after, reps[1].after
    assert reps[0].converged and a["escaped"] == {"fluid": 0, "wall": 0}
    assert reps[0].n_thin_wall_layer > 0
    for g in ("interior", "near_wall_fluid", "first_wall_layer", "near_permeable"):
        assert a[g]["kernel_sum_dev_max"] < 0.6 * held[g]["kernel_sum_dev_max"], g
    assert a["first_wall_layer"]["kernel_sum_dev_max"] < 0.3 * held["first_wall_layer"]["kernel_sum_dev_max"]
    assert a["first_wall_layer"]["kernel_sum_dev_max"] < 1e-2
    for layer in ("first_wall_layer", "first_fluid_layer"):
        assert a[layer]["surface_dist_min"] >= 0.25 - 1e-6
        assert a[layer]["surface_dist_minus_half_dx_rms"] < 0.1


def test_packing_band_one_layer_beyond_the_support(pipe, shell, lattice, packed):
    # the fluid moves up to R + dx from the wall (default band): where the band meets
    # the frozen lattice one more layer shares the surface layers' uneven spread.
    # Measured on this pipe: max beyond R 4.1e-3 (band R: 5.8e-3), RMS 1.6e-3 both
    _, rep = packed
    _, narrow = _pack(pipe, shell, lattice, max_iter=600, band=R)
    assert rep.n_moving > narrow.n_moving
    a, b = rep.after["interior"], narrow.after["interior"]
    assert a["kernel_sum_dev_max"] < 0.8 * b["kernel_sum_dev_max"]
    assert a["kernel_sum_dev_max"] < 5e-3          # validation-data 3.5: interior max


def test_packing_faces_parallel_to_lattice_planes(octagon):
    # a face parallel to a lattice plane leaves its dithered first layer with a
    # fractional layer per area (0.5-1.5) over the whole face: held at dx/2 (default)
    # it cannot spread evenly; left free to settle (floor 0.5, pull 0) it does, away
    # from dx/2. Measured on this octagon (faces parallel to (100) and (110)): near-wall
    # max 6.7e-2 default, 5.2e-3 free; wall layer 6.6e-2 / 1.4e-2; layers 0.12 / 0.20
    # dx RMS from dx/2 (the two targets exclude each other here, see the packing module;
    # apothem 37.25 dx, 16 dx long)
    held, free, dithered = _pack_variants(octagon, {}, {"floor": 0.5, "pull": 0.0}, {"members": True})
    for rep in (held, free, dithered):
        assert rep.converged and rep.after["escaped"] == {"fluid": 0, "wall": 0}
    # the members of the layer by error diffusion of the cube fractions in the slab
    # within dx (``members=True``): the slab holds its volume's count, one layer per
    # area on each side of a (100) face, and the layers stay held at dx/2. Measured:
    # near-wall max 3.7e-3, wall layer 7.6e-3, interior 4.5e-3 (2.2e-2 by default);
    # layers 0.023 / 0.019 dx from dx/2 (before the corners' particles joined the
    # members' error diffusion: 3.2e-3, 1.8e-2 on the (100) faces with a lattice plane
    # on them, 5.5e-3)
    d, h = dithered.after, held.after
    assert dithered.sides["members_beyond_dx"] > 0 < dithered.sides["within_dx_not_members"]
    assert held.sides["members_beyond_dx"] == 0 == held.sides["within_dx_not_members"]
    assert abs(dithered.sides["fluid_count_minus_volume_dithered"]) <= 1.0
    assert d["near_wall_fluid"]["kernel_sum_dev_max"] < min(1e-2, 0.1 * h["near_wall_fluid"]["kernel_sum_dev_max"])
    for g in ("interior", "first_wall_layer"):
        assert d[g]["kernel_sum_dev_max"] < 0.5 * h[g]["kernel_sum_dev_max"], g
    for layer in ("first_wall_layer", "first_fluid_layer"):
        assert d[layer]["surface_dist_minus_half_dx_rms"] < min(0.05, 0.3 * h[layer]["surface_dist_minus_half_dx_rms"])
    assert held.after["near_wall_fluid"]["kernel_sum_dev_max"] > 3e-2
    assert free.after["near_wall_fluid"]["kernel_sum_dev_max"] < 1e-2
    assert free.after["first_wall_layer"]["kernel_sum_dev_max"] < 0.5 * held.after["first_wall_layer"]["kernel_sum_dev_max"]
    assert free.after["first_wall_layer"]["surface_dist_minus_half_dx_rms"] > \
        held.after["first_wall_layer"]["surface_dist_minus_half_dx_rms"]


def test_packing_dithered_members_at_facet_edges(pipe, shell, lattice, packed):
    # members by error diffusion (members=True) on this pipe of 48 facets 1.3 dx wide:
    # the wall particles next to a facet edge (their offset point on the fluid side
    # within 0.5 dx of the next facet, so they cannot change sides) join the members'
    # error diffusion too; as members by distance they held 20 particles per lattice
    # plane where the slab has 14.5 layers' worth, the wall layer 8 % over its volume's
    # count. Measured (default in brackets): kernel-sum max interior 3.5e-3 (4.0e-3),
    # near wall 3.4e-3 (4.8e-3), wall layer 3.0e-3 (5.3e-3), beside the patches 5.4e-3
    # (9.2e-3); wall layer mean +1.05e-3 (+3.5e-3), 191 iterations (134). With those
    # particles members by distance (until 2026-12-22): wall layer max 8.6e-3, mean +5.5e-3
    _, rep = _pack(pipe, shell, lattice, max_iter=600, members=True)
    a, d = rep.after, packed[1].after
    assert rep.converged and a["escaped"] == {"fluid": 0, "wall": 0}
    assert rep.sides["members_beyond_dx"] > 0 < rep.sides["within_dx_not_members"]
    assert a["interior"]["kernel_sum_dev_max"] < min(1e-2, d["interior"]["kernel_sum_dev_max"])
    for g in ("near_wall_fluid", "first_wall_layer", "near_permeable"):
        assert a[g]["kernel_sum_dev_max"] < min(1e-2, 0.8 * d[g]["kernel_sum_dev_max"]), g
    assert abs(a["first_wall_layer"]["kernel_sum_dev_mean"]) < 0.5 * d["first_wall_layer"]["kernel_sum_dev_mean"]
    for layer in ("first_wall_layer", "first_fluid_layer"):
        assert a[layer]["surface_dist_minus_half_dx_rms"] < 0.05
        assert a[layer]["surface_dist_min"] >= 0.5 - 1e-6


def test_packing_wall_normals_follow_moved_particles(packed, lattice):
    out, _ = packed
    w = out.kind == Kind.WALL
    n = out.extra["normal"][w]
    moved = np.linalg.norm(out.x[w] - lattice.particles.x[w], axis=1) > 0
    assert moved.any()
    inside_tube = (out.x[w, 2] > 0.6e-3) & (out.x[w, 2] < 1.4e-3) & moved
    radial = -out.x[w][inside_tube, :2] / np.hypot(out.x[w][inside_tube, 0], out.x[w][inside_tube, 1])[:, None]
    assert np.all(np.einsum("ij,ij->i", n[inside_tube, :2], radial) > 0.9)
    assert np.allclose(np.linalg.norm(n[inside_tube], axis=1), 1.0)


@pytest.mark.slow
def test_packing_deterministic_and_improves_perturbed_start(pipe, shell, lattice):
    # a seeded jitter of 0.2 dx: kernel-sum spread and residual fall, nothing escapes
    p1, r1 = _pack(pipe, shell, lattice, max_iter=80, perturb=0.2, seed=1)
    p2, _ = _pack(pipe, shell, lattice, max_iter=80, perturb=0.2, seed=1)
    p3, _ = _pack(pipe, shell, lattice, max_iter=1, perturb=0.2, seed=2)
    assert np.array_equal(p1.x, p2.x) and not np.array_equal(p1.x, p3.x)
    # without the dithering the lattice's sides stay
    p4, r4 = _pack(pipe, shell, lattice, max_iter=1, dither=False)
    assert r4.sides == {} and np.array_equal(p4.kind, lattice.particles.kind)
    b, a = r1.before, r1.after
    assert a["escaped"] == {"fluid": 0, "wall": 0}
    for g in ("near_wall_fluid", "first_wall_layer"):
        assert a[g]["kernel_sum_dev_max"] < 0.5 * b[g]["kernel_sum_dev_max"]
    # (the pinned wall layer keeps the normal part of its residual: the constraint force)
    assert a["near_wall_fluid"]["residual_rms"] < 0.5 * b["near_wall_fluid"]["residual_rms"]


@pytest.mark.slow
def test_packing_nozzle_coarse_no_escape(tmp_path):
    """The parametric nozzle at dx = 0.4 mm: walls of 0.1 mm, thinner than dx, put
    their wall particles on the medial surface; nothing leaves its volume."""
    from pipeline.geometry.cad import build_nozzle
    from pipeline.geometry.packing import pack
    from pipeline.geometry.patches import read_patched_stl
    from pipeline.geometry.repair import repair
    from pipeline.geometry.schema import Nozzle
    dx = 4e-4
    build_nozzle(Nozzle(), tmp_path, mesh_size=1e-3, mesh_curvature=16)
    mesh, _ = repair(read_patched_stl(tmp_path / "fluid.stl"), dx=dx)
    (sv, sf), _, _ = build_shell(mesh, 3 * dx)
    lat = build_lattice(mesh, sv[sf], dx, 3 * dx, PhaseSpec(0, [], [1.0]))
    # pinned (pull = 1) with the gentler step alpha 0.2, momentum 0.7: the layers sit on
    # the offset, or on the medial surface of the walls thinner than dx. (With the
    # default step, 0.4 / 0.85, more unpinned fluid particles come within dx of the wall
    # at this coarse dx and the fluid layer's figure is 0.09-0.12: measured). The lattice's
    # sides (no dithering): with them the pinned layers' count changes and the next layer
    # fills in within dx of the wall (0.062 / 0.060 dx here, measured)
    _, rep = pack(lat.particles, mesh, sv[sf], dx=dx, h=dx, R=3 * dx, max_iter=100, pull=1.0,
                  alpha=0.2, momentum=0.7, dither=False)
    b, a = rep.before, rep.after
    assert a["escaped"] == {"fluid": 0, "wall": 0}
    assert a["first_wall_layer"]["n_thin"] > 0
    for layer in ("first_wall_layer", "first_fluid_layer"):
        assert a[layer]["surface_dist_minus_half_dx_rms_thick"] < 0.05
        assert b[layer]["surface_dist_minus_half_dx_rms"] > 0.2
    # released (the default): still no escape, and still far from the lattice's staircase
    out, rep = pack(lat.particles, mesh, sv[sf], dx=dx, h=dx, R=3 * dx, max_iter=100)
    assert rep.after["escaped"] == {"fluid": 0, "wall": 0}
    for layer in ("first_wall_layer", "first_fluid_layer"):
        assert rep.after[layer]["surface_dist_minus_half_dx_rms_thick"] < 0.5 * b[layer]["surface_dist_minus_half_dx_rms"]
    out2, _ = pack(lat.particles, mesh, sv[sf], dx=dx, h=dx, R=3 * dx, max_iter=100)
    assert np.array_equal(out.x, out2.x)


def test_packing_kernel_sum_pressure_holds_the_frozen_sums(pipe):
    """kappa > 0 adds a pressure from the kernel-sum deviation of every particle in a
    mover's support, frozen ones included (pack's docstring). On the pipe with the
    default members (measured 2026-12-25, kappa 0 / 3, max): interior 3.55e-3 / 3.31e-3,
    near-wall fluid 3.38e-3 / 1.66e-3, wall layer 2.96e-3 / 2.06e-3, and the interior RMS
    7.5e-4 / 5.6e-4, in 191 / 173 iterations. It fails if the weight is not applied (the
    two runs equal)."""
    base, kap = _pack_variants(pipe, {"members": True}, {"members": True, "kappa": 3.0})
    b, k = base.after, kap.after
    assert k["escaped"] == {"fluid": 0, "wall": 0}
    assert k["interior"]["kernel_sum_dev_max"] < b["interior"]["kernel_sum_dev_max"]
    assert k["near_wall_fluid"]["kernel_sum_dev_max"] < 0.7 * b["near_wall_fluid"]["kernel_sum_dev_max"]
    assert k["first_wall_layer"]["kernel_sum_dev_max"] < 0.9 * b["first_wall_layer"]["kernel_sum_dev_max"]
    assert k["interior"]["kernel_sum_dev_rms"] < 0.85 * b["interior"]["kernel_sum_dev_rms"]
