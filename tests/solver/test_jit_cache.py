"""The pair passes are closures; Numba keys their on-disk cache by the pickled closure
variables. A captured dispatcher pickles with a fresh uuid per process, which made every
process compile every pass again: the key must be the same in two processes."""

import subprocess
import sys

PROBE = r"""
import hashlib
from numba.core.serialize import dumps
from solver.scheme import make_force_pass
from solver.terms.density import make_renormalised_density_gradient, make_summation_density
from solver.terms.surface_tension import make_colour_gradient, make_curvature
from solver.terms.walls import make_wall_state
from pipeline.geometry.packing import _sums_for
fns = [make_force_pass("quintic", 2, "morris", True, True, True, True, "hu_adams"),
       make_summation_density(0, 3), make_renormalised_density_gradient(0, 2),
       make_wall_state(0, 3), make_colour_gradient(0, 2), make_curvature(0, 3), _sums_for("quintic")]
for f in fns:
    cells = f.py_func.__closure__ or ()
    print(hashlib.sha256(dumps(tuple(c.cell_contents for c in cells))).hexdigest())
"""


def closure_keys():
    out = subprocess.run([sys.executable, "-c", PROBE], check=True, capture_output=True, text=True)
    return out.stdout.split()


def test_pass_cache_keys_are_the_same_in_two_processes():
    first, second = closure_keys(), closure_keys()
    assert len(first) == 7
    assert first == second
