"""Small closed meshes for the geometry tests (built with trimesh, tagged by plane)."""

import numpy as np
import pytest


def pipe_mesh(radius=1e-3, length=2e-3, sections=48):
    """Closed cylinder along z, 0 <= z <= length: inlet (z = 0), outlet (z = L), wall."""
    import trimesh

    from pipeline.geometry.patches import PatchedMesh
    m = trimesh.creation.cylinder(radius=radius, height=length, sections=sections)
    m.apply_translation([0, 0, length / 2])
    t = m.triangles
    g = np.full(len(t), 3, np.int32)
    g[np.all(np.abs(t[:, :, 2]) < 1e-12, axis=1)] = 1
    g[np.all(np.abs(t[:, :, 2] - length) < 1e-12, axis=1)] = 2
    return PatchedMesh(np.asarray(m.vertices), np.asarray(m.faces), g, ["inlet", "outlet", "wall"],
                       {"inlet": "inlet", "outlet": "outlet", "wall": "wall_noslip"}).oriented()


@pytest.fixture(scope="session")
def pipe():
    return pipe_mesh()
