"""Scenes are validated before any work: errors name the file, the key and the fix."""

import pytest
import yaml

from pipeline.scene import SceneError, load_scene
from pipeline.validation import CASES, scene_path
from pipeline.units import to_si

BASE = {"name": "t", "dim": 2, "dx": 0.01, "domain": {"lo": [0, 0], "hi": [1, 1], "periodic": [True, True]},
        "phases": [{"name": "g", "preset": "paper_gas"}], "time": {"t_end": 1.0, "output_interval": 0.1}}


def write(tmp_path, data, name="s.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data))
    return p


def test_defaults_are_the_papers(tmp_path):
    s = load_scene(write(tmp_path, BASE))
    assert s.h_over_dx == 1.0 and s.kernel == "quintic"
    assert (s.time.C1, s.time.C2, s.time.C3, s.time.C4) == (0.5, 0.25, 0.25, 0.5)
    g = s.phases[0]
    assert (g.rho0, g.mu, g.gamma, g.c) == (13.2, 18.61e-6, 1.0, 340.0)


@pytest.mark.parametrize("patch,key,needle", [
    ({"dxx": 1}, "dxx", "unknown key"),
    ({"dx": -0.1}, "dx", "greater than 0"),
    ({"dx": "5 m/s"}, "dx", "is a velocity, expected a length"),
    ({"dim": 4}, "dim", "2 or 3"),
    ({"time": {"t_end": 1.0}}, "time.output_interval", "missing"),
    ({"phases": [{"name": "g", "preset": "paper_gas", "rho0": "1 kg"}]}, "phases[0].rho0", "unit"),
    ({"domain": {"lo": [0, 0], "hi": [1, 1], "periodic": [True]}}, "domain", "periodic needs 2"),
])
def test_bad_scenes_refused_with_key(tmp_path, patch, key, needle):
    p = write(tmp_path, {**BASE, **patch})
    with pytest.raises(SceneError) as e:
        load_scene(p)
    msg = str(e.value)
    assert str(p) in msg and needle in msg and key.split(".")[0].split("[")[0] in msg


def test_units_converted():
    assert to_si("33.33 um", "length") == pytest.approx(33.33e-6)
    assert to_si("11 bar", "pressure") == 11e5
    assert to_si("63.6 g/s^2", "surface_tension") == pytest.approx(0.0636)
    with pytest.raises(ValueError, match="unknown unit"):
        to_si("3 furlongs", "length")


def test_extends_merges_base(tmp_path):
    write(tmp_path, BASE, "base.yaml")
    s = load_scene(write(tmp_path, {"extends": "base.yaml", "dx": "5 mm"}))
    assert s.dx == pytest.approx(0.005) and s.phases[0].name == "g"


@pytest.mark.parametrize("case", list(CASES))
def test_every_validation_scene_is_valid(case):
    load_scene(scene_path(case))


def test_cli_reports_scene_error(tmp_path, capsys):
    from pipeline.cli import main
    p = write(tmp_path, {**BASE, "physics": {"viscosityy": True}})
    assert main(["solve", str(p), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "physics.viscosityy" in err and "unknown key" in err
