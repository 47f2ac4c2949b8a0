"""MPI domain decomposition (solver.parallel) equals the serial run.

Each case runs serially in-process and under ``mpiexec -n N`` (the ``mpich`` wheel's
launcher in this environment; 4 ranks oversubscribe the 2 cores of the development
machine, which changes timing, never results). Compared after a fixed number of steps
(the last checkpoint), particles matched by id.

Tolerance: |parallel - serial| <= RTOL x the field's scale (its largest serial value;
for p, at least rho0 c^2 of the EOS). A rank sums the same neighbour terms as the
serial run but in the order of its own memory layout (the neighbour list follows the
cell order of owned + ghost particles), and floating-point addition is not
associative, so results differ in the last bits (measured: <= 7e-13 relative after
10-60 steps, the largest in drho of Taylor-Green on 4 ranks); RTOL = 1e-10 leaves two
orders of margin for other compilers' rounding, while a missing or stale ghost changes
a sum by a whole neighbour's term, ~1e-2 relative. Ids, kinds and
masses must be equal exactly (no particle lost, duplicated or renumbered).
"""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline.solve import solve
from solver.io import latest_checkpoint, read_checkpoint, read_snapshot, list_snapshots
from solver.parallel.decomposition import Slabs, balanced_cuts, histogram
from solver.neighbours import Box, build_neighbour_list

pytestmark = pytest.mark.mpi

ROOT = Path(__file__).resolve().parents[2]
DRIVER = Path(__file__).with_name("mpi_driver.py")
RTOL = 1e-10
#: name -> (validation scene, edits for a small short run, steps)
CASES = {
    "taylor-green": ("taylor-green.yaml", {"dx": 0.05, "time": {"t_end": 0.02, "output_interval": 0.01}}, 10),
    "poiseuille": ("poiseuille.yaml", {"dx": 1e-4, "domain": {"hi": [1e-3, 1e-3]},
                                       "time": {"t_end": 1.0, "output_interval": 0.5}}, 30),
    # 60 steps: the first inlet buffer layer crosses its markers, so new particles
    # (ids from the global counter) and outflow conversions happen during the run
    "open-channel": ("open-channel.yaml", {}, 60),
    # two phases with CSF surface tension: the colour-gradient refresh and Hu & Adams.
    # Perturbed lattice: on the perfect one, normals at the square's corners are exactly
    # perpendicular and the curvature's face test (n_a . n_b <= 0) flips on round-off,
    # so even a serial run changes with the memory order (measured: kappa off by 0.46
    # at 10 particles after permuting the input); not a property of the decomposition.
    "square-droplet": ("square-droplet.yaml", {"dx": 0.05, "time": {"t_end": 1.0, "output_interval": 0.5},
                                               "initial": {"perturb": 0.05, "seed": 7}}, 10),
}


def _merge(base: dict, upd: dict) -> dict:
    out = dict(base)
    for k, v in upd.items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    d = tmp_path_factory.mktemp("mpi")
    scenes = {}
    for name, (src, upd, _) in CASES.items():
        s = _merge(yaml.safe_load((ROOT / "config" / "validation" / src).read_text()), upd)
        scenes[name] = d / f"{name}.yaml"
        scenes[name].write_text(yaml.safe_dump(s))
    return d, scenes


def state(rundir):
    ps, st = read_checkpoint(latest_checkpoint(rundir))
    o = np.argsort(ps.id)
    return {k: v[o] for k, v in ps.fields().items()}, st, ps


def deviation(ref_dir, run_dir, scene) -> dict[str, float]:
    """Largest relative deviation per float field; asserts exact equality of the rest."""
    a, sa, pa = state(ref_dir)
    b, sb, pb = state(run_dir)
    assert np.array_equal(a["id"], b["id"]) and pa.next_id == pb.next_id
    assert sa["step"] == sb["step"] and sa["time"] == pytest.approx(sb["time"], rel=1e-13, abs=0)
    for k in ("kind", "phase", "m"):
        assert np.array_equal(a[k], b[k]), k
    assert a["m"].sum() == b["m"].sum()  # same masses summed in the same (id) order
    ph = yaml.safe_load(Path(scene).read_text())["phases"][0]
    out = {}
    for k, va in a.items():
        if va.dtype.kind != "f" or not va.size:
            continue
        scale = np.abs(va).max()
        if k == "p":
            scale = max(scale, ph["rho0"] * ph["c"] ** 2)
        out[k] = float(np.abs(va - b[k]).max() / scale) if scale > 0 else float(np.abs(b[k]).max())
    return out


@pytest.fixture(scope="module")
def serial(work):
    d, scenes = work
    for name, (_, _, steps) in CASES.items():
        solve(scenes[name], d / f"{name}-serial", progress=False, max_steps=steps)
    return d


def tg_cli(d, scenes, out) -> list[str]:
    return ["-m", "pipeline.cli", "solve", str(scenes["taylor-green"]), "--out", str(d / out),
            "--max-steps", str(CASES["taylor-green"][2]), "--quiet", "--threads-per-rank", "1"]


@pytest.fixture(scope="module")
def two_ranks(work, mpirun):
    """`mpiexec -n 2 airblast solve` for Taylor-Green; one 2-rank launch of the driver
    for the wall and open-boundary cases, the first half of open-channel (restart
    test) and the collective unit checks. (Every process JIT-compiles each scheme
    variant it meets, ~7 s: the launches are grouped to pay it once per rank.)"""
    d, scenes = work
    r = mpirun(2, tg_cli(d, scenes, "taylor-green-2"))
    assert "2 ranks" in r.stdout
    jobs = [[str(scenes[n]), str(d / f"{n}-2"), steps, False] for n, (_, _, steps) in CASES.items()
            if n != "taylor-green"]
    jobs.append([str(scenes["open-channel"]), str(d / "oc-restart"), 30, False])
    jobs.append("units")
    (d / "jobs2.json").write_text(json.dumps(jobs))
    r = mpirun(2, [str(DRIVER), str(d / "jobs2.json")])
    return d, r.stdout


@pytest.mark.parametrize("case", list(CASES))
def test_two_ranks_match_serial(serial, two_ranks, work, case):
    d, scenes = work
    dev = deviation(d / f"{case}-serial", d / f"{case}-2", scenes[case])
    assert max(dev.values()) < RTOL, dev


def test_open_channel_creates_ids_across_ranks(serial, two_ranks):
    """The comparison above is only meaningful for inlets if particles were created."""
    d = serial
    first, _ = read_snapshot(list_snapshots(d / "open-channel-serial")[0])
    _, _, last = state(d / "open-channel-2")
    assert last.next_id > first.next_id


def test_restart_with_another_rank_count(serial, two_ranks, work):
    """30 steps on 2 ranks, then a serial restart for 30 more, equals 60 serial steps."""
    d, scenes = work
    solve(scenes["open-channel"], d / "oc-restart", restart=True, progress=False, max_steps=30)
    dev = deviation(d / "open-channel-serial", d / "oc-restart", scenes["open-channel"])
    assert max(dev.values()) < RTOL, dev


def test_collectives_rebalance_migrate_and_stop_together(two_ranks):
    counts = json.loads(two_ranks[1].strip().splitlines()[-1])["counts"]
    assert sum(counts) == 200 + 400


def test_gathered_run_directory_has_the_serial_files(serial, two_ranks):
    d = serial
    for sub in ("snapshots", "checkpoints"):
        names = sorted(p.name for p in (d / f"taylor-green-2/{sub}").iterdir())
        assert names == sorted(p.name for p in (d / f"taylor-green-serial/{sub}").iterdir())
    assert (d / "taylor-green-2/run.xdmf").read_text() == (d / "taylor-green-serial/run.xdmf").read_text()
    a, _ = read_snapshot(list_snapshots(d / "taylor-green-2")[-1])
    assert np.all(np.diff(a.id) > 0)  # gathered output is sorted by id (docs/mpi.md)


def test_cli_one_rank_is_the_serial_code_path(serial, work, mpirun):
    """`mpiexec -n 1` does not initialise MPI and gives the serial result bit for bit."""
    d, scenes = work
    mpirun(1, tg_cli(d, scenes, "tg-1"))
    assert max(deviation(d / "taylor-green-serial", d / "tg-1", scenes["taylor-green"]).values()) == 0.0


@pytest.mark.slow
def test_four_ranks_oversubscribed_all_cases_and_restart_2_to_4(serial, two_ranks, work, mpirun):
    """4 ranks on 2 cores: `mpiexec -n 4 airblast solve` for Taylor-Green, the driver
    for the others; then open-channel 30 steps on 2 ranks restarted on 4."""
    d, scenes = work
    assert "4 ranks" in mpirun(4, tg_cli(d, scenes, "taylor-green-4")).stdout
    jobs = [[str(scenes[n]), str(d / f"{n}-4"), steps, False] for n, (_, _, steps) in CASES.items()
            if n != "taylor-green"]
    (d / "jobs4.json").write_text(json.dumps(jobs))
    mpirun(4, [str(DRIVER), str(d / "jobs4.json")])
    for n in CASES:
        dev = deviation(d / f"{n}-serial", d / f"{n}-4", scenes[n])
        assert max(dev.values()) < RTOL, (n, dev)
    jobs = [[str(scenes["open-channel"]), str(d / "oc-2to4"), 30, False]]
    (d / "jobs2b.json").write_text(json.dumps(jobs))
    mpirun(2, [str(DRIVER), str(d / "jobs2b.json")])
    (d / "jobs4b.json").write_text(json.dumps([[str(scenes["open-channel"]), str(d / "oc-2to4"), 30, True]]))
    mpirun(4, [str(DRIVER), str(d / "jobs4b.json")])
    dev = deviation(d / "open-channel-serial", d / "oc-2to4", scenes["open-channel"])
    assert max(dev.values()) < RTOL, dev


# -- decomposition arithmetic (no MPI) --------------------------------------------

def test_balanced_cuts_split_counts_evenly():
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.uniform(0, 0.2, 9000), rng.uniform(0.2, 1, 1000)])  # skewed
    cuts = balanced_cuts(histogram(x, 1024, 0.0, 1.0), 0.0, 1.0, 4)
    counts = np.bincount(np.searchsorted(cuts, x, side="right"), minlength=4)
    assert counts.sum() == x.size and np.all(np.abs(counts - 2500) < 0.01 * x.size)


def test_neighbour_lists_of_leading_rows_only():
    """Halo rows (after n_rows) get empty lists; the owned rows' lists are unchanged."""
    x = np.random.default_rng(2).uniform(0, 1, (300, 2))
    box = Box.make([0, 0], [1, 1], [True, True])
    full = build_neighbour_list(x, box, 0.1, 16)
    part = build_neighbour_list(x, box, 0.1, 16, n_rows=200)
    assert np.array_equal(part.count[:200], full.count[:200]) and not part.count[200:].any()
    for i in range(200):
        assert np.array_equal(part.nbr[i, :part.count[i]], full.nbr[i, :full.count[i]])


def test_periodic_distance_and_extent():
    box = Box.make([0, 0], [1, 1], [True, False])
    sl = Slabs(box, 0, np.array([0.5]))
    # rank 0's slab [0, 0.5): a particle that drifted to 0.99 is next to it, not far away
    assert sl.extent(0, np.array([0.01, 0.3, 0.99])) == pytest.approx((-0.01, 0.3))
    d = sl.distance(np.array([0.95, 0.6, 0.25]), (0.0, 0.5))
    assert d == pytest.approx([0.05, 0.1, 0.0])
    free = Slabs(Box.make([0, 0], [1, 1], [False, False]), 0, np.array([0.5]))
    assert free.distance(np.array([0.95]), (0.0, 0.5)) == pytest.approx([0.45])
