import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
MPIEXEC = Path(sys.executable).parent / "mpiexec"


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def _mpirun(n: int, args: list[str], timeout: float = 600) -> subprocess.CompletedProcess:
    """``mpiexec -n n python ARGS`` in the repository root, one Numba thread a rank;
    fails the test with the output unless it exits 0."""
    assert MPIEXEC.exists(), f"{MPIEXEC} missing: `pip install -e .` installs the mpich wheel"
    env = dict(os.environ, NUMBA_NUM_THREADS="1", PYTHONPATH=str(ROOT))
    r = subprocess.run([str(MPIEXEC), "-n", str(n), sys.executable, *args], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"mpiexec -n {n} failed:\n{r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="session")
def mpirun():
    """:func:`_mpirun` (the mpich wheel's launcher beside the interpreter)."""
    return _mpirun
