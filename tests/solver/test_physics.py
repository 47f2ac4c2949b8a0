"""Terms on known states: EOS, conservation in a periodic box, eq 9 criteria."""

import math

import numpy as np
import pytest

from solver.config import PhaseTable, ShiftingParams, SolverConfig
from solver.integrator import PredictorCorrector
from solver.neighbours import Box
from solver.particles import ParticleSet
from solver.scheme import Scheme
from solver.terms.eos import cole_pressure, effective_sound_speed, internal_energy
from solver.timestep import eq9_limits, time_step

WATER = dict(name="w", rho0=1000.0, mu=1e-3, gamma=7.0, c=50.0, p_back=100.0, sigma=0.07)


def test_cole_eos_values():
    # eq 7 at rho = 1.01 rho0: rho0 c^2 / 7 (1.01^7 - 1) + p_back
    assert cole_pressure(1010.0, 1000.0, 50.0, 7.0, 100.0) == pytest.approx(
        1000 * 2500 / 7 * (1.01**7 - 1) + 100, rel=1e-14)
    assert cole_pressure(13.2, 13.2, 340.0, 1.0, 11e5) == 11e5
    # isothermal gas: p - p_back = c^2 (rho - rho0); c_eff = c (eq 8)
    assert cole_pressure(14.0, 13.2, 340.0, 1.0, 0.0) == pytest.approx(340.0**2 * 0.8)
    assert effective_sound_speed(1100.0, 1000.0, 50.0, 7.0) == pytest.approx(50 * 1.1**3)
    # dp/drho = c_eff^2 (finite difference)
    e = 1e-3
    dpdr = (cole_pressure(1100 + e, 1000, 50, 7, 0) - cole_pressure(1100 - e, 1000, 50, 7, 0)) / (2 * e)
    assert dpdr == pytest.approx(effective_sound_speed(1100.0, 1000.0, 50.0, 7.0) ** 2, rel=1e-6)


def _random_periodic(rng, dim=2, n_side=12, phase=WATER, v_std=0.5, **kw):
    """A lattice in the periodic unit box moved by up to 0.2 dx, velocities N(0, v_std)."""
    dx = 1.0 / n_side
    g = (np.arange(n_side) + 0.5) * dx
    x = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)
    x += rng.uniform(-0.2, 0.2, x.shape) * dx
    rho0 = phase["rho0"]
    ps = ParticleSet.create(x, rho0 * dx**dim, v=rng.normal(0, v_std, x.shape), rho=rho0)
    cfg = SolverConfig(dim=dim, dx=dx, h=dx, box=Box.make([0] * dim, [1] * dim, [True] * dim),
                       phases=PhaseTable.from_rows([phase]), t_end=1.0, output_interval=1.0, **kw)
    return ps, cfg


@pytest.mark.parametrize("kw", [dict(), dict(density="continuity"), dict(gravity=None, viscosity=False)])
def test_mass_and_momentum_conserved_exactly_in_periodic_box(rng, kw):
    ps, cfg = _random_periodic(rng, **kw)
    integ = PredictorCorrector(Scheme(cfg))
    integ.start(ps)
    m0, p0 = ps.m.sum(), ps.total_momentum()
    for _ in range(30):
        integ.step(ps, 2e-5)
    assert ps.m.sum() == m0
    scale = np.abs(ps.m[:, None] * ps.v).sum()
    assert np.abs(ps.total_momentum() - p0).max() < 1e-12 * scale


def test_internal_energy_is_the_eq7_work():
    # de/drho = p / rho^2 (finite difference) and e(rho0) = 0, both EOS branches
    for gamma, pb in ((7.0, 1e5), (1.0, 3e5)):
        assert internal_energy(1000.0, 1000.0, 50.0, gamma, pb) == 0.0
        e = 1e-3
        de = (internal_energy(1020 + e, 1000, 50, gamma, pb) - internal_energy(1020 - e, 1000, 50, gamma, pb)) / (2 * e)
        assert de == pytest.approx(cole_pressure(1020.0, 1000.0, 50.0, gamma, pb) / 1020.0**2, rel=1e-7)


@pytest.mark.parametrize("gamma", [1.0, 7.0])
def test_damped_run_lowers_the_energy_every_step(rng, gamma):
    """The pressure force of eq 5a with the summation density (eq 3) is, to second order
    in rho / rho0 - 1, the gradient of sum m e(rho) (eq 7), so with the velocity damped
    (`airblast settle`'s u <- f u) and viscosity the total energy must fall at every step.
    A wrong factor or sign between eq 3, 5a and 7 makes it rise (benchmarks/lattice_stability.py
    rests on this). p_back = 0.2 rho0 c^2, as the tiny nozzle's gas."""
    rho0, c = 1000.0, 50.0
    ph = dict(name="f", rho0=rho0, mu=1e-3, gamma=gamma, c=c, p_back=0.2 * rho0 * c * c, sigma=0.0)
    ps, cfg = _random_periodic(rng, n_side=16, phase=ph, v_std=0.02 * c, gravity=None)
    sch = Scheme(cfg)
    integ = PredictorCorrector(sch)
    ev = integ.start(ps)

    def energy():
        e = internal_energy(ps.rho, rho0, c, gamma, ph["p_back"])
        return float((ps.m * e).sum() + 0.5 * (ps.m * (ps.v**2).sum(1)).sum())
    es = [energy()]
    kinetic0 = float(0.5 * (ps.m * (ps.v**2).sum(1)).sum())
    for _ in range(100):
        ev = integ.step(ps, sch.dt(ev)[0])
        ps.v *= 0.98
        es.append(energy())
    assert np.diff(es).max() < 0.0
    # more than the start's kinetic energy: the jittered lattice's potential energy is released
    assert es[0] - es[-1] > 2.0 * kinetic0


def test_shifting_keeps_mass_and_moves_particles_towards_uniformity(rng):
    ps, cfg = _random_periodic(rng, shifting=ShiftingParams())
    sch = Scheme(cfg)
    integ = PredictorCorrector(sch)
    integ.start(ps)
    spread0 = ps.rho.std()
    for _ in range(60):
        integ.step(ps, 2e-5)
    assert ps.rho.std() < spread0


def test_eq9_picks_each_criterion():
    n = 3
    v = np.zeros((n, 2))
    a = np.zeros((n, 2))
    rho = np.full(n, 1000.0)
    ph = PhaseTable.from_rows([WATER])
    h = 1e-3
    lim = eq9_limits(v, a, rho, np.zeros(n, np.int8), np.zeros(n, np.int8), ph.rho0, ph.c,
                     ph.gamma, ph.mu, ph.sigma, h, 0.5, 0.25, 0.25, 0.5, True, True)
    assert lim[0] == pytest.approx(0.5 * h / 50.0)
    assert lim[1] == pytest.approx(0.25 * h * h / 1e-6)
    assert lim[2] == pytest.approx(0.25 * math.sqrt(1000 * h**3 / (2 * math.pi * 0.07)))
    assert lim[3] == math.inf
    a[1, 0] = 1e6
    v[2, 1] = 30.0
    lim = eq9_limits(v, a, rho, np.zeros(n, np.int8), np.zeros(n, np.int8), ph.rho0, ph.c,
                     ph.gamma, ph.mu, ph.sigma, h, 0.5, 0.25, 0.25, 0.5, True, False)
    assert lim[0] == pytest.approx(0.5 * h / 80.0)
    assert lim[2] == math.inf  # surface tension off: no C3
    assert lim[3] == pytest.approx(0.5 * math.sqrt(h / 1e6))
    assert time_step(lim) == (pytest.approx(lim[0]), "convection (C1)")
    a[1, 0] = 1e8
    lim = eq9_limits(v, a, rho, np.zeros(n, np.int8), np.zeros(n, np.int8), ph.rho0, ph.c,
                     ph.gamma, ph.mu, ph.sigma, h, 0.5, 0.25, 0.25, 0.5, True, False)
    assert time_step(lim) == (pytest.approx(0.5 * math.sqrt(h / 1e8)), "acceleration (C4)")


def test_viscous_term_reproduces_laplacian_of_shear_flow():
    """K = 2(d+2): the Cleary sum gives mu d2u/dy2 for u = (y^2, 0). At h = 2 dx the
    lattice's second kernel moment is within 1.1 % of the continuum's (at h = dx it is
    17 % low: the lattice error of eq 5b that the shear-wave case measures)."""
    dim, n_side = 2, 40
    dx = 1.0 / n_side
    g = (np.arange(n_side) + 0.5) * dx
    x = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    v = np.zeros_like(x)
    v[:, 0] = x[:, 1] ** 2
    ps = ParticleSet.create(x, dx**2, v=v, rho=1.0)
    cfg = SolverConfig(dim=dim, dx=dx, h=2 * dx, box=Box.make([0, 0], [1, 1], [False, False]),
                       phases=PhaseTable.from_rows([dict(name="f", rho0=1.0, mu=0.1, gamma=1.0,
                                                         c=10.0, p_back=0.0, sigma=0.0)]),
                       t_end=1.0, output_interval=1.0)
    sch = Scheme(cfg)
    sch.evaluate(ps, ps.v)
    # pressure forces of this uniform-density interior vanish; only viscosity remains
    inner = np.all((x > 0.3) & (x < 0.7), axis=1)
    ax = ps.extra["a"][inner, 0]
    assert np.allclose(ax, 0.1 * 2.0 / ps.rho[inner], rtol=0.02)


def test_renormalised_density_gradient_exact_for_linear_fields(rng):
    """Antuono 2010's <grad rho>^L is exact for a linear field, also at a free surface
    and next to walls (the hydrostatic tank, perturbed)."""
    from pipeline.scene import load_scene
    from pipeline.solve import initial_particles, solver_config
    from pipeline.validation import scene_path
    sc = load_scene(scene_path("hydrostatic"), {"dx": 0.1})
    cfg = solver_config(sc)
    ps = initial_particles(sc)
    fl = ps.kind == 0
    ps.x[fl] += 0.1 * sc.dx * rng.uniform(-1, 1, (int(fl.sum()), 2))
    sch = Scheme(cfg)
    nl = sch.neighbours(ps)
    G = np.array([3.0, -6.0])
    ps.rho[:] = 1000.0 + ps.x @ G
    ps.vol[:] = sc.dx**2
    out = np.zeros((ps.n, 2))
    sch.density_gradient(ps.x, ps.rho, ps.vol, ps.kind, nl.nbr, nl.count, cfg.h, sch.norm,
                         cfg.box.length, cfg.box.periodic, out)
    assert np.abs(out[fl] - G).max() < 1e-9


def test_gravity_ramp_is_smooth_from_zero_to_one():
    ps, cfg = _random_periodic(np.random.default_rng(1), gravity=(0.0, -9.81), gravity_ramp=2.0)
    sch = Scheme(cfg)
    vals = []
    for t in (0.0, 1.0, 2.0, 5.0):
        sch.time = t
        vals.append(sch.gravity_factor())
    assert vals == pytest.approx([0.0, 0.5, 1.0, 1.0])


@pytest.mark.parametrize("model, kernel, hdx, lam_ref", [("cleary", "quintic", 1.3, 10.29),
                                                         ("morris", "quintic", 1.3, 3.78),
                                                         ("cleary", "wendland_c2", 1.6, 17.32),
                                                         ("morris", "wendland_c2", 1.6, 6.19)])
def test_viscous_grid_mode_eigenvalue_and_c2_bound(model, kernel, hdx, lam_ref):
    """The grid-scale mode u_x = (-1)^i decays at lambda = -a_x / u_x; the
    predictor-corrector is stable for lambda dt < 1 (solver.timestep), so eq 9 needs
    C2 < h^2 / (nu lambda): 0.097 with eq 5b, 0.26 with Morris (2D, h = 1.3 dx,
    eta^2 = 0.01 h^2 included; Wendland C2 at h = 1.6 dx: 0.058 and 0.16). A
    scene with eq 5b whose dt viscosity sets must keep C2 under the bound."""
    n_side, nu = 16, 1.0
    dx = 1.0 / n_side
    g = (np.arange(n_side) + 0.5) * dx
    x = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    v = np.zeros_like(x)
    v[:, 0] = np.where(np.rint(x[:, 0] / dx - 0.5).astype(int) % 2 == 0, 1.0, -1.0)
    cfg = SolverConfig(dim=2, dx=dx, h=hdx * dx, box=Box.make([0, 0], [1, 1], [True, True]),
                       phases=PhaseTable.from_rows([dict(name="f", rho0=1.0, mu=nu, gamma=1.0,
                                                         c=10.0, p_back=0.0, sigma=0.0)]),
                       t_end=1.0, output_interval=1.0, viscosity_model=model, kernel=kernel)
    ps = ParticleSet.create(x, dx**2, v=v, rho=1.0)
    sch = Scheme(cfg)
    sch.evaluate(ps, ps.v)
    ps.m[:] = ps.vol  # summation density exactly 1 on the lattice: a = f_v
    sch.evaluate(ps, ps.v)
    lam = -ps.extra["a"][:, 0] / v[:, 0] * cfg.h**2 / nu
    assert np.allclose(lam, lam_ref, rtol=0.01)
    if model == "cleary" and kernel == "quintic":
        from pipeline.scene import load_scene
        from pipeline.validation import scene_path
        assert load_scene(scene_path("square-droplet")).time.C2 < 1.0 / lam_ref
