"""Parametric nozzle: volumes vs the analytic profile, patches, STL tags."""

import numpy as np
import pytest

from pipeline.geometry.cad import nozzle_profile, polygon_area_volume
from pipeline.geometry.schema import NOZZLE_PATCHES, Nozzle


def test_profile_closed_and_volume_of_simple_parts():
    nz = Nozzle()
    prof = nozzle_profile(nz)
    e = prof.edges
    for a, b in zip(e, e[1:] + e[:1]):
        assert np.allclose(a.pts[-1], b.pts[0], atol=1e-12)
    _, v = polygon_area_volume(prof.polygon())
    # the cavity alone (pi R^2 L) is a lower bound; the cavity + entrainment cylinder an upper one
    R = nz.cavity_diameter / 2
    assert np.pi * R**2 * nz.cavity_length < v < np.pi * R**2 * (nz.cavity_length + nz.nozzle_length)


def test_schema_refuses_inconsistent_wall():
    with pytest.raises(ValueError, match="wall"):
        Nozzle(liquid_r_in="2.7 mm")


@pytest.mark.slow
def test_build_nozzle_patches_and_volume(tmp_path):
    from pipeline.geometry.cad import build_nozzle
    from pipeline.geometry.patches import read_patched_stl
    r = build_nozzle(Nozzle(), tmp_path, mesh_size=1e-3, mesh_curvature=16)
    # OCC volume equals the revolution of the (splined) profile
    assert r.volume_cad == pytest.approx(r.volume_pappus, rel=1e-4)
    m = read_patched_stl(tmp_path / "fluid.stl")
    assert m.names == list(NOZZLE_PATCHES)
    assert set(np.unique(m.group)) == set(range(1, 8))
    assert m.to_trimesh().is_watertight
    # tessellation error of the STL volume
    assert m.volume() == pytest.approx(r.volume_cad, rel=5e-3)
    # inlet annulus areas: pi (Ro^2 - Ri^2) from Table 1
    a = m.areas()
    area = lambda n: a[m.group == m.group_of(n)].sum()
    assert area("inlet_liquid") == pytest.approx(np.pi * (3.1e-3**2 - 2.6e-3**2), rel=2e-2)
    assert area("inlet_entrainment") == pytest.approx(np.pi * (6.2e-3**2 - 3.8e-3**2), rel=2e-2)
