"""Data layout on disk, atomic writes, and restart identity (incl. SIGKILL mid-run)."""

import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
import yaml

from pipeline.solve import solve
from solver.io import latest_checkpoint, list_snapshots, read_checkpoint, read_snapshot, write_snapshot
from solver.particles import Kind, ParticleSet

SCENE = {
    "name": "restart", "dim": 2, "dx": 0.05, "domain": {"lo": [0, 0], "hi": [1, 1], "periodic": [True, True]},
    "phases": [{"name": "f", "rho0": 1.0, "mu": 0.01, "gamma": 1.0, "c": 10.0}],
    "physics": {"shifting": {"enabled": True}},
    "time": {"t_end": 0.06, "output_interval": 0.02},
    "output": {"checkpoint_every": 10, "fields": ["a"], "probes": [[0.25, 0.5], [0.6, 0.1]]},
    "initial": {"velocity": {"profile": "taylor_green"}, "perturb": 0.1, "seed": 3},
}


def write_scene(tmp_path, **upd):
    s = {**SCENE, **upd}
    p = tmp_path / "scene.yaml"
    p.write_text(yaml.safe_dump(s))
    return p


def final_state(rundir):
    ps, at = read_snapshot(list_snapshots(rundir)[-1])
    o = np.argsort(ps.id)
    return at, {k: v[o] for k, v in ps.fields().items()}


def test_snapshot_layout_and_hand_written_file(tmp_path):
    ps = ParticleSet.create(np.random.default_rng(0).uniform(size=(7, 3)), 2.0, kind=Kind.WALL)
    write_snapshot(tmp_path / "s.h5", ps, time=1.5, step=3, dx=0.1)
    with h5py.File(tmp_path / "s.h5") as h5:
        assert {"id", "x", "v", "rho", "p", "m", "vol", "phase", "kind"} <= set(h5)
        assert h5["id"].dtype == np.int64 and h5["phase"].dtype == np.int8
        assert h5["x"].shape == (7, 3) and h5["x"].attrs["unit"] == "m"
        assert h5.attrs["time"] == 1.5 and h5.attrs["dim"] == 3
    # a file written by hand with only the minimal fields is readable
    with h5py.File(tmp_path / "hand.h5", "w") as h5:
        h5["id"] = np.arange(4)
        h5["x"] = np.zeros((4, 2))
        h5["v"] = np.ones((4, 2))
        h5["m"] = np.ones(4)
        h5["rho"] = np.full(4, 2.0)
        h5["phase"] = np.zeros(4, np.int8)
        h5["kind"] = np.zeros(4, np.int8)
        h5.attrs.update(time=0.0, step=0, dx=0.1, dim=2)
    ps2, _ = read_snapshot(tmp_path / "hand.h5")
    assert ps2.n == 4 and np.allclose(ps2.vol, 0.5)


def test_ids_never_reused_after_removal_and_append():
    ps = ParticleSet.create(np.zeros((5, 2)), 1.0)
    ps = ps.take(np.array([0, 1, 2]))
    new = ps.append(ParticleSet.create(np.ones((2, 2)), 1.0))
    assert new.tolist() == [5, 6] and len(set(ps.id.tolist())) == ps.n


def test_run_directory_contents(tmp_path):
    scene = write_scene(tmp_path)
    solve(scene, tmp_path / "run", progress=False)
    run = tmp_path / "run"
    snaps = list_snapshots(run)
    assert [read_snapshot(s)[1]["time"] for s in snaps] == pytest.approx([0, 0.02, 0.04, 0.06])
    assert (run / "run.xdmf").read_text().count("<Grid Name=\"snap\"") == 4
    assert (run / "scene.yaml").read_text().startswith("# airblast")
    assert latest_checkpoint(run) is not None
    assert not list(run.rglob("*.tmp"))


def test_restart_is_bit_identical(tmp_path):
    scene = write_scene(tmp_path)
    solve(scene, tmp_path / "full", progress=False)
    solve(scene, tmp_path / "part", progress=False, max_steps=25)
    solve(scene, tmp_path / "part", progress=False, restart=True)
    a_at, a = final_state(tmp_path / "full")
    b_at, b = final_state(tmp_path / "part")
    assert a_at["step"] == b_at["step"]
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    # the probe series continues exactly too
    with h5py.File(tmp_path / "full" / "probes.h5") as fa, h5py.File(tmp_path / "part" / "probes.h5") as fb:
        assert fa["v"].shape[0] == a_at["step"] + 1
        for k in ("time", "v", "p"):
            assert np.array_equal(fa[k][...], fb[k][...]), k


def test_restart_with_a_longer_run_and_finer_output(tmp_path):
    # continuing a run further with a finer output interval: outputs resume after the
    # checkpoint's time at the new interval (the stored index counted the old one)
    solve(write_scene(tmp_path), tmp_path / "run", progress=False, max_steps=25)
    t_ck = float(read_checkpoint(latest_checkpoint(tmp_path / "run"))[1]["time"])
    solve(write_scene(tmp_path, time={"t_end": 0.08, "output_interval": 0.005}), tmp_path / "run",
          progress=False, restart=True)
    times = [float(read_snapshot(f)[1]["time"]) for f in list_snapshots(tmp_path / "run")]
    new = [t for t in times if t > t_ck + 1e-12]
    assert new and new[-1] == pytest.approx(0.08)
    assert np.allclose(np.diff(new), 0.005) and new[0] - t_ck <= 0.005 + 1e-12


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_restart_after_sigkill_is_bit_identical(tmp_path):
    scene = write_scene(tmp_path, time={"t_end": 0.2, "output_interval": 0.02})
    solve(scene, tmp_path / "full", progress=False)
    cmd = [sys.executable, "-m", "pipeline.cli", "solve", str(scene), "--out", str(tmp_path / "killed"), "--quiet"]
    proc = subprocess.Popen(cmd)
    deadline = time.time() + 120
    ck = tmp_path / "killed" / "checkpoints"
    while time.time() < deadline:  # kill once a checkpoint beyond the first exists
        if ck.is_dir() and len([p for p in ck.glob("ckpt_*.h5")]) >= 2:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert latest_checkpoint(tmp_path / "killed") is not None
    subprocess.run(cmd + ["--restart"], check=True)
    a_at, a = final_state(tmp_path / "full")
    b_at, b = final_state(tmp_path / "killed")
    assert a_at["step"] == b_at["step"]
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_divergence_stops_with_message_and_keeps_checkpoint(tmp_path):
    from solver.run import SolverDiverged
    # a time step far beyond eq 9 makes the run blow up
    scene = write_scene(tmp_path, time={"t_end": 1.0, "output_interval": 0.5, "dt_fixed": 0.05})
    with pytest.raises(SolverDiverged, match=r"diverged at step \d+ .*(non-finite|blow-up|collapsed).*last good checkpoint"):
        solve(scene, tmp_path / "bad", progress=False)
    assert latest_checkpoint(tmp_path / "bad") is not None
    assert list((tmp_path / "bad").glob("failed_*.h5"))


def test_probes_sample_the_flow_and_feed_spectra(tmp_path):
    from pipeline.post.spectra import read_probes
    scene = write_scene(tmp_path)
    solve(scene, tmp_path / "run", progress=False)
    t, xp, v = read_probes(tmp_path / "run")
    assert xp.shape == (2, 2) and v.shape == (len(t), 2, 2) and np.all(np.diff(t) > 0)
    # t = 0: Taylor-Green velocity at the probe (0.25, 0.5): u = -cos(pi/2) sin(pi) = 0, v = sin(pi/2) cos(pi) = -1
    assert v[0, 0] == pytest.approx([0.0, -1.0], abs=0.05)


def test_duplicate_ids_are_refused():
    from solver.particles import ParticleSet
    ps = ParticleSet.create(np.zeros((4, 2)), 1.0)
    ids = ps.id.copy()
    ids[3] = ids[1]
    with pytest.raises(ValueError, match="not unique"):
        ParticleSet(dim=2, id=ids, x=ps.x, v=ps.v, rho=ps.rho, p=ps.p, m=ps.m, vol=ps.vol,
                    phase=ps.phase, kind=ps.kind)
