"""The benchmark cases of `run_suite.py` (whole solver processes) and `roofline.py`
(per-stage timers), in one table.

``warmup``: steps run untimed before the timed ones, so the timing sees the particles as
a run has them (off the lattice, neighbour counts spread, cell order aged), not the
initial lattice: on the lattice the branch-free quintic kernel (843f0bc) timed 11 %
slower on the dam break while whole runs were 21-26 % faster. The counts put each case
past its initial transient: Taylor-Green nx = 100 500 steps (t = 0.23 of the 0.5 of its
validation run), dam break 400, shear wave 40, the 160,000-particle Taylor-Green 100;
the tiny nozzle starts from its lattice file as the DAG's solve starts from the packed
one (0).

Resolutions: dx = 1 / N (the validation cases' reference length is 1 m).
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TINY_PARTICLES = ROOT / "results/tiny_nozzle/lattice/particles.h5"

CASES = {
    "taylor-green-2d": {"scene": "config/validation/taylor-green.yaml", "over": {"dx": 1 / 100},
                        "warmup": 500, "about": "2D Taylor-Green nx = 100 (10,000 particles), delta+-SPH, periodic"},
    "taylor-green-2d-large": {"scene": "config/validation/taylor-green.yaml", "over": {"dx": 1 / 400},
                              "warmup": 100, "about": "2D Taylor-Green nx = 400 (160,000 particles; beyond L3)"},
    "shear-wave-3d": {"scene": "config/validation/shear-wave.yaml", "over": {"dx": 1 / 40},
                      "warmup": 40, "about": "3D periodic shear wave N = 40 (16,000 particles), summation "
                                             "density, Morris viscosity"},
    "dam-break-2d": {"scene": "config/validation/dam-break.yaml", "over": {"dx": 1 / 100},
                     "warmup": 400, "about": "2D dam break, 100 particles across the column, walls, gravity"},
    "tiny-nozzle-3d": {"scene": "config/tiny_nozzle.yaml",
                       "over": {"initial": {"fill": "file", "path": str(TINY_PARTICLES)}},
                       "warmup": 0, "needs": TINY_PARTICLES,
                       "about": "3D tiny nozzle: two phases, surface tension, walls, 5 permeable patches"},
}
