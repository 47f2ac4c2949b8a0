"""Run one validation case into DIR: DIR/run (run directory), DIR/result.json, DIR/<case>.png."""

from __future__ import annotations

from pathlib import Path

from solver.io import write_json_atomic

from solver.run import SolverDiverged, run

from ..scene import load_scene
from ..solve import initial_particles, solver_config
from . import RESULT_KEYS, case_module, observed_order, resolutions, scene_path


def run_case(name: str, out, *, resolution: int | None = None, shifting: bool | None = None,
             progress: bool = True, extra_overrides: dict | None = None) -> dict:
    """``extra_overrides`` (scene keys) shorten a case for tests, e.g. ``{"time": ...}``."""
    mod = case_module(name)
    res = resolution or resolutions(name)[0]
    overrides = {**mod.overrides(res), **(extra_overrides or {})}
    if shifting is not None:
        overrides.setdefault("physics", {})["shifting"] = {"enabled": shifting}
    path = scene_path(name)
    scene = load_scene(path, overrides)
    out = Path(out)
    rundir = out / "run"
    try:
        stats = run(solver_config(scene), initial_particles(scene, path), rundir,
                    scene_yaml=scene.to_yaml(), progress=progress)
    except SolverDiverged as e:  # a failed case still reports, with the reason
        result = {"case": name, "dim": scene.dim, "resolution": res, "n_particles": None,
                  "n_steps": None, "wall_s": None, "particle_steps_per_s": None,
                  "metrics": {"diverged": str(e)}, "reference": None, "tolerance": None,
                  "passed": False}
        write_json_atomic(out / "result.json", result)
        return result
    ev = mod.evaluate(rundir, scene)
    result = {
        "case": name, "dim": scene.dim, "resolution": res, "n_particles": stats.n_particles,
        "n_steps": stats.n_steps, "wall_s": stats.wall_s,
        "particle_steps_per_s": stats.particle_steps_per_s,
        "metrics": {**ev["metrics"], "pair_evaluations_per_s": stats.pairs_per_s,
                    "first_step_s": stats.first_step_s},
        "reference": ev["reference"], "tolerance": ev["tolerance"], "passed": bool(ev["passed"]),
        "scheme": {"density": scene.physics.density, "shifting": scene.physics.shifting.enabled,
                   "viscosity": scene.physics.viscosity, "h_over_dx": scene.h_over_dx,
                   "kernel": scene.kernel},
    }
    assert all(k in result for k in RESULT_KEYS)
    mod.plot(rundir, scene, result, out / f"{name}.png")
    write_json_atomic(out / "result.json", result)
    return result


def run_convergence(name: str, out, *, shifting: bool | None = None, progress: bool = False) -> dict:
    """The case at its three resolutions; the observed order of its main error."""
    mod = case_module(name)
    res = resolutions(name)[1]
    out = Path(out)
    rows = [run_case(name, out / f"res_{r}", resolution=r, shifting=shifting, progress=progress)
            for r in res]
    errs = [r["metrics"].get(mod.MAIN_ERROR, float("nan")) for r in rows]
    summary = {"case": name, "error": mod.MAIN_ERROR, "resolutions": list(res),
               "errors": errs, "wall_s": [r["wall_s"] for r in rows],
               "n_particles": [r["n_particles"] for r in rows],
               "observed_order": observed_order(res, errs),
               "error_falls": all(b < a for a, b in zip(errs, errs[1:])),
               "passed": [r["passed"] for r in rows]}
    write_json_atomic(out / "convergence.json", summary)
    return summary
