"""Short versions of the validation cases, asserting the tolerances of their references."""

import json

import pytest

from pipeline.validation import RESULT_KEYS, observed_order
from pipeline.validation.runner import run_case


def test_taylor_green_short_with_shifting(tmp_path):
    r = run_case("taylor-green", tmp_path, resolution=25, progress=False,
                 extra_overrides={"time": {"t_end": 0.1, "output_interval": 0.05}})
    assert set(RESULT_KEYS) <= set(json.loads((tmp_path / "result.json").read_text()))
    assert (tmp_path / "taylor-green.png").stat().st_size > 0
    # exact decay to t = 0.1 within the nx = 25 tolerance of the full case
    assert r["metrics"]["linf_max_velocity"] < 0.04
    assert r["metrics"]["ke_error"] < 0.02


def test_taylor_green_without_shifting_is_worse(tmp_path):
    kw = dict(resolution=25, progress=False, extra_overrides={"time": {"t_end": 0.3, "output_interval": 0.1}})
    on = run_case("taylor-green", tmp_path / "on", **kw)
    off = run_case("taylor-green", tmp_path / "off", shifting=False, **kw)
    assert off["metrics"]["ke_error"] > 2 * on["metrics"]["ke_error"]


def test_shear_wave_short(tmp_path):
    r = run_case("shear-wave", tmp_path, resolution=10, progress=False,
                 extra_overrides={"time": {"t_end": 0.1, "output_interval": 0.05}})
    # decay exp(-4 pi^2 nu t) = exp(-0.197) to t = 0.1; the h = dx lattice error of
    # eq 5b (10-17 %) allows up to 3 % here, the sign of a wrong K would give > 20 %
    assert r["metrics"]["amplitude_error"] < 0.03
    assert r["metrics"]["cross_velocity_max"] < 1e-3


def test_rest_state_short(tmp_path):
    dt = 1.4705882352941178e-10
    r = run_case("rest-state", tmp_path, progress=False,
                 extra_overrides={"time": {"t_end": 500 * dt, "output_interval": 100 * dt, "dt_fixed": dt}})
    assert r["n_steps"] == 500
    assert r["metrics"]["max_velocity_over_c"] < 1e-12
    assert r["metrics"]["max_displacement_over_dx"] < 1e-12


def test_observed_order():
    assert observed_order([10, 20, 40], [0.4, 0.1, 0.025]) == pytest.approx(2.0)
