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
    dt = 0.5 * 1.2 * dx / c0  # C1 h / c0 at the case's h = 1.2 dx
    r = run_case("hydrostatic", tmp_path, resolution=20, progress=False,
                 extra_overrides={"time": {"t_end": 600 * dt, "output_interval": 200 * dt, "dt_fixed": dt},
                                  "physics": {"gravity_ramp": 200 * dt}})
    assert r["metrics"]["pressure_error"] < 0.02
    assert r["metrics"]["penetrations"] == 0


def test_dam_break_front_short(tmp_path):
    r = run_case("dam-break", tmp_path, resolution=12, progress=False,
                 extra_overrides={"time": {"t_end": 0.3, "output_interval": 0.03}})
    # front ahead of the experiment by no more than 25 % in T at this coarse resolution,
    # and never faster than the shallow-water bound
    lead = [abs(v) for vs in r["metrics"]["time_lead_per_point"].values() for v in vs]
    assert lead and max(lead) < 0.25
    assert r["metrics"]["leads_experiment"]
    # and with PySPH's stock case at equal front advance (5.1 % over the full run)
    assert r["metrics"]["cross_code_time_deviation"] < 0.08


def test_dam_break_references():
    from pipeline.validation import dam_break as db
    assert max(abs(v) for v in db.cross_code_deviation(db.PYSPH_T, db.PYSPH_Z)) < 1e-12
    # the experiments lag an instant release: PySPH leads every M&M point, by over
    # 20 % in T at the first ones (gate removal)
    leads = db._leads(db.PYSPH_T, db.PYSPH_Z)
    assert all(v < 0 for vs in leads.values() for v in vs)
    assert leads["mm_2.25in"][0] < -0.2 and leads["mm_1.125in"][0] < -0.2


def couette(y, t, v0=2.5e-5, nu=1e-6, L=1e-3, terms=400):
    """Couette start-up series (validation-data 1b)."""
    import numpy as np
    u = v0 * y / L
    for n in range(1, terms):
        u = u + 2 * v0 / (n * math.pi) * (-1) ** n * np.sin(n * math.pi * y / L) * \
            math.exp(-n * n * math.pi**2 * nu * t / L**2)
    return u


def test_couette_moving_wall(tmp_path):
    """A wall moving at u_w drags the fluid through the virtual no-slip velocity."""
    import numpy as np
    from pipeline.solve import solve
    from solver.io import list_snapshots, read_snapshot
    assert couette(0.5e-3, 0.225) == pytest.approx(1.07726e-5, rel=1e-4)  # table 1b
    scene = tmp_path / "couette.yaml"
    import yaml
    from pipeline.validation import scene_path
    d = yaml.safe_load(scene_path("poiseuille").read_text())
    dx = 1e-4
    d.update(dx=dx, domain={"lo": [0, 0], "hi": [10 * dx, 1e-3], "periodic": [True, False]},
             time={"t_end": 0.225, "output_interval": 0.225})
    d["phases"][0]["c"] = 2.5e-4
    d["physics"]["gravity"] = None
    d["initial"]["walls"] = [{"side": "y-"}, {"side": "y+", "velocity": [2.5e-5, 0.0]}]
    scene.write_text(yaml.safe_dump(d))
    solve(scene, tmp_path / "run", progress=False)
    ps, _ = read_snapshot(list_snapshots(tmp_path / "run")[-1])
    fl = ps.kind == 0
    err = np.abs(ps.v[fl, 0] - couette(ps.x[fl, 1], 0.225)).max() / 2.5e-5
    assert err < 0.03


def test_swirl_decay_march_matches_the_annulus_eigenmode():
    """Uniform u_z, Gamma0 = r u_1(r), u_1 the first annulus eigenfunction of
    u'' + u'/r - u/r^2 = -lam^2 u (J1/Y1 combination, zero at both walls): the exact decay
    is exp(-nu lam^2 z / U)."""
    import numpy as np
    from scipy.optimize import brentq
    from scipy.special import j1, y1

    from pipeline.validation.swirl_pipe import march_angular_momentum

    a, b, nu, U = 0.4, 1.0, 0.005, 1.0
    f = lambda lam: j1(lam * b) * y1(lam * a) - j1(lam * a) * y1(lam * b)
    lam = brentq(f, 0.8 * math.pi / (b - a), 1.2 * math.pi / (b - a))
    r = np.linspace(a, b, 801)
    gamma0 = r * (j1(lam * r) * y1(lam * a) - j1(lam * a) * y1(lam * r))
    z = [0.5, 2.0]
    got = march_angular_momentum(r, np.full_like(r, U), gamma0, nu, z, dz=1e-3)
    for zk, g in zip(z, got):
        ratio = np.trapezoid(g, r) / np.trapezoid(gamma0, r)
        assert ratio == pytest.approx(math.exp(-nu * lam**2 * zk / U), rel=2e-4)


def test_initial_velocity_continues_the_inlet_profile():
    import numpy as np

    from pipeline.permeable import inlet_velocity
    from pipeline.scene import CONFIG_DIR, SceneError, load_scene
    from pipeline.solve import initial_particles

    path = CONFIG_DIR / "validation" / "swirl-pipe.yaml"
    scene = load_scene(path, {"dx": 0.25})
    ps = initial_particles(scene, path)
    fl = ps.kind == 0
    assert np.allclose(ps.v[fl], inlet_velocity(scene.boundaries[0], ps.x[fl], 3))
    assert (ps.v[fl, 2] > 0).all()  # every fluid particle moves downstream
    with pytest.raises(SceneError, match="no boundaries entry of type inlet"):
        initial_particles(load_scene(path, {"dx": 0.25, "boundaries": []}), path)
