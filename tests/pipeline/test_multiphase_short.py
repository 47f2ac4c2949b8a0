"""Short versions of the multiphase validation cases (issue 4), with their checks."""

import json

import numpy as np
import pytest

from pipeline.scene import load_scene
from pipeline.solve import box_lattice
from pipeline.validation import RESULT_KEYS, scene_path
from pipeline.validation.runner import run_case


def test_liquid_sheet_short_runs_conserves_mass(tmp_path):
    """Paper materials (ratio 93, mu_l 0.2 Pa s, sigma 0.0636), 100 m/s gas: 90 steps."""
    r = run_case("liquid-sheet", tmp_path, resolution=10, progress=False,
                 extra_overrides={"time": {"t_end": 2.0e-5, "output_interval": 1.0e-5}})
    assert set(RESULT_KEYS) <= set(json.loads((tmp_path / "result.json").read_text()))
    m = r["metrics"]
    assert m["finite"] and m["mass_error"] == 0.0 and m["phase_mass_error"] == 0.0
    assert m["ke_max_over_initial"] <= 1.05
    assert m["max_density_error"] < 0.01
    assert r["passed"]


def test_liquid_sheet_four_particles_across_stays_quiet(tmp_path):
    """N = 20 (4 particles across the sheet, the nozzle's resolution) to t = 8e-5 s,
    ~700 steps. Measured at t = 8e-5 s: the density-weighted interface pressure
    (Adami 2010) pumps the gas's energy into the liquid rows (22 % density error,
    diverged at 9.1e-5 s; at p_back = 1e4 Pa at 5.9e-5 s); p_back = 1e4 Pa with the
    Hu & Adams 2006 form lets the gas go tensile (15 %); the scene's settings: 0.1 %,
    KE falling."""
    r = run_case("liquid-sheet", tmp_path, resolution=20, progress=False,
                 extra_overrides={"time": {"t_end": 8.0e-5, "output_interval": 2.0e-5}})
    m = r["metrics"]
    assert r["passed"] and m["finite"]
    assert m["ke_max_over_initial"] <= 1.0 + 1e-9
    assert m["max_density_error"] < 0.01


def test_square_droplet_short(tmp_path):
    """N = 20 (R/dx = 3.4) to t = 0.3: the square rounds off, area within 2 %,
    parasitic velocity decays; the jump is only checked to be the right sign and
    order here (the full case checks 5 % at R/dx >= 13)."""
    r = run_case("square-droplet", tmp_path, resolution=20, progress=False,
                 extra_overrides={"time": {"t_end": 0.3, "output_interval": 0.1}})
    m = r["metrics"]
    assert m["area_error"] < 0.02
    assert 0.5 < m["pressure_jump"] / r["reference"]["pressure_jump"] < 1.5
    assert m["max_velocity_history"][-1] < m["max_velocity_history"][1]


def test_oscillating_droplet_short(tmp_path):
    """Ratio 1 at N = 40 (R/dx = 8), the full 0.5 s: one period within the first-order
    relaxed tolerance (15 % here, 5 % at R/dx = 24) of the viscous normal mode, and far
    from Lamb's inviscid period (nu = 0.05 lengthens it by 24 %). Measured at N = 120:
    0.01 % from the viscous mode."""
    r = run_case("oscillating-droplet", tmp_path, resolution=40, progress=False)
    m = r["metrics"]
    assert r["passed"] and m["period_error"] <= r["tolerance"]["period_error"]
    assert m["period_error_lamb"] > 0.1
    assert m["area_error"] < 0.02


def test_rayleigh_taylor_initial_state_is_layered_and_hydrostatic():
    sc = load_scene(scene_path("rayleigh-taylor"), {"dx": 0.05})
    ps = box_lattice(sc)
    fl = ps.kind == 0
    heavy = ps.phase == 1
    x, y = ps.x[:, 0], ps.x[:, 1]
    iface = 1 - 0.15 * np.sin(2 * np.pi * x)
    assert np.all(heavy[fl] == (y[fl] > iface[fl]))
    # hydrostatic: p grows downwards with the local density
    p = ps.rho - np.array([1.0, 1.8])[ps.phase]  # c^2 (rho - rho0) / c^2
    col = fl & (np.abs(x - 0.025) < 1e-9)
    order = np.argsort(-y[col])
    assert np.all(np.diff(p[col][order]) > 0)
    dp_total = p[col][order][-1] * 100.0**2
    assert dp_total == pytest.approx(1.8 * (2 - iface[col][0]) + 1.0 * iface[col][0] - 0.05 * 1.0, rel=0.05)


def test_rayleigh_taylor_short_conserves_phases(tmp_path):
    r = run_case("rayleigh-taylor", tmp_path, resolution=10, progress=False,
                 extra_overrides={"time": {"t_end": 0.2, "output_interval": 0.1}})
    m = r["metrics"]
    assert m["mass_error_max"] < 1e-12
    assert m["volume_error_max"] < 0.01
    assert m["spike_monotonic"]


def test_pairing_metric_sees_a_pair_across_the_periodic_seam():
    """pairing(): 0 on the lattice; a particle moved to 0.3 dx of its neighbour across
    the periodic boundary pairs the two (2 of the phase's particles)."""
    from solver.particles import ParticleSet
    from pipeline.validation.multiphase import pairing
    sc = load_scene(scene_path("square-droplet"), {"dx": 0.1})
    g = (np.arange(10) + 0.5) * 0.1
    x = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    ps = ParticleSet.create(x, 0.01, rho=1.0)
    ps.phase[:] = 1
    assert pairing(ps, sc) == {"fraction_by_phase": {"outer": 0.0, "drop": 0.0},
                               "min_separation_dx": pytest.approx(1.0)}
    ps.x[0, 0] = 0.98  # the point (0.05, 0.05) moved to 0.03 from (0.95, 0.05), across x = 1
    p = pairing(ps, sc)
    assert p["fraction_by_phase"]["drop"] == pytest.approx(2 / 100)
    assert p["min_separation_dx"] == pytest.approx(0.3)
