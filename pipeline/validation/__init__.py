"""Named validation cases: a scene in ``config/validation/``, a reference (analytic
or published, with its source), tolerances written next to it, and a runner that
writes ``result.json`` (the keys of ``RESULT_KEYS``), the run directory and a plot."""

from __future__ import annotations

import importlib
import math
from pathlib import Path

from ..scene import CONFIG_DIR

RESULT_KEYS = ("case", "dim", "resolution", "n_particles", "n_steps", "wall_s",
               "particle_steps_per_s", "metrics", "reference", "tolerance", "passed")

#: case name -> module implementing it
CASES = {
    "taylor-green": "pipeline.validation.taylor_green",
    "shear-wave": "pipeline.validation.shear_wave",
    "shear-wave-cleary": "pipeline.validation.shear_wave",
    "rest-state": "pipeline.validation.rest_state",
    "poiseuille": "pipeline.validation.poiseuille",
    "hydrostatic": "pipeline.validation.hydrostatic",
    "open-channel": "pipeline.validation.open_channel",
    "dam-break": "pipeline.validation.dam_break",
    "swirl-pipe": "pipeline.validation.swirl_pipe",
    "square-droplet": "pipeline.validation.square_droplet",
    "square-droplet-1000": "pipeline.validation.square_droplet",
    "oscillating-droplet": "pipeline.validation.oscillating_droplet",
    "oscillating-droplet-1000": "pipeline.validation.oscillating_droplet",
    "rayleigh-taylor": "pipeline.validation.rayleigh_taylor",
    "liquid-sheet": "pipeline.validation.liquid_sheet",
}


def case_module(name: str):
    if name not in CASES:
        raise KeyError(f"unknown validation case {name!r}; known: {', '.join(CASES)}")
    return importlib.import_module(CASES[name])


def resolutions(name: str) -> tuple[int, tuple[int, ...]]:
    """(default, the three of a convergence run) of a case: its module's, unless the module
    gives this variant its own in ``CASE_RESOLUTIONS`` (a costlier density ratio)."""
    mod = case_module(name)
    return getattr(mod, "CASE_RESOLUTIONS", {}).get(name, (mod.DEFAULT_RESOLUTION, mod.RESOLUTIONS))


def scene_path(name: str) -> Path:
    return CONFIG_DIR / "validation" / f"{name}.yaml"


def observed_order(resolutions, errors) -> float | None:
    """Least-squares slope of log(error) against log(resolution), negated."""
    pts = [(math.log(r), math.log(e)) for r, e in zip(resolutions, errors) if e > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    num = sum((p[0] - mx) * (p[1] - my) for p in pts)
    den = sum((p[0] - mx) ** 2 for p in pts)
    return -num / den
