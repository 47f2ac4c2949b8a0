"""Small closed meshes for the geometry tests (built with trimesh, tagged by plane)."""

import numpy as np
import pytest


def _tagged_along_z(m, length):
    """PatchedMesh of a trimesh spanning 0 <= z <= length: inlet (z = 0), outlet
    (z = L), wall (the rest)."""
    from pipeline.geometry.patches import PatchedMesh
    t = m.triangles
    g = np.full(len(t), 3, np.int32)
    g[np.all(np.abs(t[:, :, 2]) < 1e-12, axis=1)] = 1
    g[np.all(np.abs(t[:, :, 2] - length) < 1e-12, axis=1)] = 2
    return PatchedMesh(np.asarray(m.vertices), np.asarray(m.faces), g, ["inlet", "outlet", "wall"],
                       {"inlet": "inlet", "outlet": "outlet", "wall": "wall_noslip"}).oriented()


def pipe_mesh(radius=1e-3, length=2e-3, sections=48):
    """Closed cylinder along z, 0 <= z <= length: inlet (z = 0), outlet (z = L), wall."""
    import trimesh
    m = trimesh.creation.cylinder(radius=radius, height=length, sections=sections)
    m.apply_translation([0, 0, length / 2])
    return _tagged_along_z(m, length)


def coax_mesh(r0=0.8e-3, r1=0.98e-3, r2=1.5e-3, length=1.6e-3, sections=48):
    """A core (r < r0) and an annulus (r1 < r < r2) along z, 0 <= z <= length, apart
    by a tube wall r1 - r0 thick with fluid on both faces; patches as pipe_mesh's."""
    import trimesh
    m = trimesh.util.concatenate([trimesh.creation.cylinder(radius=r0, height=length, sections=sections),
                                  trimesh.creation.annulus(r_min=r1, r_max=r2, height=length, sections=sections)])
    m.apply_translation([0, 0, length / 2])
    return _tagged_along_z(m, length)


def octagon_mesh(apothem=3.725e-3, length=1.6e-3):
    """A regular octagonal prism along z, 0 <= z <= length, its faces parallel to the
    lattice's (100) and (110) planes; patches as pipe_mesh's."""
    import trimesh
    m = trimesh.creation.cylinder(radius=apothem / np.cos(np.pi / 8), height=length, sections=8)
    m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 8, [0, 0, 1]))
    m.apply_translation([0, 0, length / 2])
    return _tagged_along_z(m, length)


@pytest.fixture(scope="session")
def pipe():
    return pipe_mesh()


@pytest.fixture(scope="session")
def coax():
    return coax_mesh()


@pytest.fixture(scope="session")
def octagon():
    return octagon_mesh()
