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
       make_wall_state(0, 3), make_colour_gradient(0, 2), make_curvature(0, 3),
       _sums_for("quintic", False), _sums_for("quintic", True), _sums_for("quintic", False, True)]
for f in fns:
    cells = f.py_func.__closure__ or ()
    print(hashlib.sha256(dumps(tuple(c.cell_contents for c in cells))).hexdigest())
"""


def closure_keys():
    out = subprocess.run([sys.executable, "-c", PROBE], check=True, capture_output=True, text=True)
    return out.stdout.split()


def test_pass_cache_keys_are_the_same_in_two_processes():
    first, second = closure_keys(), closure_keys()
    assert len(first) == 9
    assert first == second


def test_cache_directory_follows_the_sources(tmp_path, monkeypatch):
    """An edit anywhere in the package (a kernel, say, inlined by a pass in another file)
    must give a new cache directory: Numba alone checks only the pass's own file."""
    import numba

    from solver.jit_cache import source_key, use_source_keyed_cache

    pkg = tmp_path / "pkg"
    (pkg / "terms").mkdir(parents=True)
    (pkg / "kernels.py").write_text("A = 1\n")
    (pkg / "terms" / "pair.py").write_text("B = 2\n")
    key = source_key([pkg])
    assert source_key([pkg]) == key
    (pkg / "terms" / "pair.py").write_text("B = 3\n")
    assert source_key([pkg]) != key

    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    path = use_source_keyed_cache([pkg], "pkg")
    assert path == tmp_path / "cache" / "airblast" / "numba" / f"pkg-{source_key([pkg])}"
    assert numba.config.CACHE_DIR == str(path)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert use_source_keyed_cache([pkg], "pkg") is None  # the user's choice stands
