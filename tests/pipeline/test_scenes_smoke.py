"""Every scene in config/ is built and run for two steps (the style guide's smoke run)."""

import pytest

from pipeline.solve import solve
from pipeline.scene import CONFIG_DIR
from solver.io import latest_checkpoint

SCENES = sorted(p for p in (CONFIG_DIR / "validation").glob("*.yaml"))


@pytest.mark.parametrize("scene", SCENES, ids=[p.stem for p in SCENES])
def test_scene_runs_two_steps(scene, tmp_path):
    st = solve(scene, tmp_path / "run", progress=False, max_steps=2)
    assert st.n_steps == 2
    assert latest_checkpoint(tmp_path / "run") is not None
