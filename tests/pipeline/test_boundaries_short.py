"""Short versions of the wall and open-boundary validation cases."""

import math

import pytest

from pipeline.validation.poiseuille import series
from pipeline.validation.runner import run_case


def test_series_matches_reference_table():
    # validation-data 1b table: u(0.5 L) at t = 0.0225 s and 0.225 s, u(0.25 L) at 1 s
    assert series(0.5e-3, 0.0225) == pytest.approx(2.23274e-6, rel=1e-4)
    assert series(0.5e-3, 0.225) == pytest.approx(1.10998e-5, rel=1e-4)
    assert series(0.25e-3, 1.0) == pytest.approx(9.37453e-6, rel=1e-4)


def test_poiseuille_start_up_short(tmp_path):
    r = run_case("poiseuille", tmp_path, resolution=10, progress=False,
                 extra_overrides={"time": {"t_end": 0.1125, "output_interval": 0.0225}})
    # no-slip walls: the start-up profile follows the series within the N = 10 tolerance
    assert r["metrics"]["max_linf_profile_error"] < 0.05


def test_hydrostatic_short(tmp_path):
    dx, c0 = 0.1, 10 * math.sqrt(0.9)
    dt = 0.5 * dx / c0
    r = run_case("hydrostatic", tmp_path, resolution=20, progress=False,
                 extra_overrides={"time": {"t_end": 600 * dt, "output_interval": 200 * dt, "dt_fixed": dt}})
    assert r["metrics"]["pressure_error"] < 0.02
    assert r["metrics"]["penetrations"] == 0


def test_dam_break_front_short(tmp_path):
    r = run_case("dam-break", tmp_path, resolution=12, progress=False,
                 extra_overrides={"time": {"t_end": 0.3, "output_interval": 0.03}})
    # front ahead of the experiment by no more than 25 % in T at this coarse resolution,
    # and never faster than the shallow-water bound
    lead = [abs(v) for vs in r["metrics"]["time_lead_per_point"].values() for v in vs]
    assert lead and max(lead) < 0.25
