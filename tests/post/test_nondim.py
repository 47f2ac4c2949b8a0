import json
import math

import pytest

from pipeline.post.nondim import Stage, nondim_numbers, write_nondim


@pytest.mark.parametrize("case,We_l,We_g", [("paper_L1", 19.39, 1037.7), ("paper_L2", 77.55, 4150.9)])
def test_paper_cases_follow_table3(tmp_path, case, We_l, We_g):
    res = write_nondim(case, tmp_path / "n.json")
    data = json.loads((tmp_path / "n.json").read_text())
    for k in ("We_l", "We_g", "Re_l", "Re_g", "Oh", "M_phi", "GLR", "M_F", "paper"):
        assert k in data
    assert res["We_l"] == pytest.approx(We_l, rel=1e-3)
    assert res["We_g"]["stage2"] == pytest.approx(We_g, rel=1e-3)
    p = data["paper"]
    assert all(p[k]["follows"] for k in ("We_l", "We_g", "M_phi", "GLR", "M_F"))
    assert not p["Re_l"]["follows"] and "reason" in p["Re_l"]
    assert not p["Oh"]["follows"] and "0.5 mm" in p["Oh"]["reason"]
    assert p["GLR"]["ours"] == pytest.approx(1.17, abs=0.005)
    assert p["M_F"]["ours"] == pytest.approx(83, abs=0.5)


def test_hand_computed_numbers():
    st = {"s": Stage(1.0e-3, 2.0e-3, 10.0, 0.0)}
    r = nondim_numbers(stages=st, liquid_r=(None, 1e-3), U_l=2.0, rho_g=1.0, mu_g=1e-5,
                       rho_l=1000.0, mu_l=1e-3, sigma=0.05)
    assert r["Re_g"]["s"] == pytest.approx(1.0 * 10 * 2e-3 / 1e-5)
    assert r["We_l"] == pytest.approx(1000 * 4 * 2e-3 / 0.05)
    assert r["Oh"] == pytest.approx(1e-3 / math.sqrt(1000 * 2e-3 * 0.05))
    A, Al = math.pi * 3e-6, math.pi * 1e-6
    assert r["GLR"] == pytest.approx(10 * A / (1000 * 2 * Al))
    assert r["M_F"] == pytest.approx(100 * A / (1000 * 4 * Al))


def test_scene_file_with_nozzle_block(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("""
phases:
  - {name: gas, preset: paper_gas}
  - {name: liquid, preset: paper_liquid}
nozzle:
  gas_phase: gas
  liquid_phase: liquid
  liquid: {r_in: 1.1e-3, r_out: 1.6e-3, U: 1.0}
  stages:
    stage1: {r_in: null, r_out: 1.0e-3, U_z: 50.0, S_w: 1.0}
    stage2: {r_in: 1.7e-3, r_out: 2.2e-3, U_z: 50.0, S_w: -1.0}
""")
    a = write_nondim(str(f), tmp_path / "a.json")
    b = write_nondim("paper_L1", tmp_path / "b.json")
    for k in ("We_l", "GLR", "M_F", "Oh", "Re_l"):
        assert a[k] == pytest.approx(b[k], rel=1e-12)
    assert "paper" not in a
