import json

import h5py
import numpy as np

from pipeline.cli import main


def test_post_subcommands_on_hand_written_run(synth, tmp_path):
    dx = 1e-4
    run = tmp_path / "run"
    a = synth.ball((0, 0, 1e-3), 4 * dx, dx)
    b = synth.ball((0, 0, 2e-3), 3 * dx, dx)
    x = np.concatenate([a, b])
    for s in range(3):
        synth.write_snapshot(run, s, 1e-5 * s, dx, x=x + [0, 0, 1e-4 * s], v=np.tile([0, 0, 10.0], (len(x), 1)),
                             phase=1)
    assert main(["droplets", str(run), "--out", str(tmp_path / "d.h5")]) == 0
    with h5py.File(tmp_path / "d.h5") as h5:
        assert h5["snap_00000002/n_particles"].shape == (2,)
    assert main(["tree", str(run), "--droplets", str(tmp_path / "d.h5"), "--out", str(tmp_path / "t.h5")]) == 0
    assert (tmp_path / "t.graphml").exists()
    assert main(["ftle", str(run), "--t0", "0", "--window", "2e-5", "--out", str(tmp_path / "f.h5")]) == 0
    with h5py.File(tmp_path / "f.h5") as h5:   # rigid translation: zero FTLE
        assert np.nanmax(np.abs(h5["ftle"][...])) < 1e-9
    assert main(["nondim", "paper_L2", "--out", str(tmp_path / "n.json")]) == 0
    assert json.loads((tmp_path / "n.json").read_text())["paper"]["GLR"]["follows"]
    assert main(["spray", str(run), "--out", str(tmp_path / "s.h5"), "--r-bins", "0:1e-3:2",
                 "--z-bins", "0:3e-3:3"]) == 0
    assert main(["momentum", str(run), "--out", str(tmp_path / "m.h5"), "--z-min", "1e-3", "--z-max", "2e-3"]) == 0
    assert main(["average", str(run), "--out", str(tmp_path / "a.h5"), "--plane-cell", "2e-4",
                 "--crown-cell", "2e-4"]) == 0
