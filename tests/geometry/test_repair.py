"""STL repair: each defect repaired or clearly refused."""

import numpy as np
import pytest

from pipeline.geometry.patches import PatchedMesh, read_patched_stl, write_patched_stl
from pipeline.geometry.repair import RepairError, repair


def _clone(m, **kw):
    d = dict(vertices=m.vertices, faces=m.faces, group=m.group, names=m.names, roles=m.roles)
    d.update(kw)
    return PatchedMesh(**d)


def test_clean_mesh_untouched(pipe):
    out, rep = repair(pipe, dx=1e-4)
    assert rep.watertight and rep.flipped_faces == 0 and rep.holes_filled == 0
    assert out.volume() == pytest.approx(pipe.volume())


def test_flipped_faces(pipe):
    f = pipe.faces.copy()
    f[:7] = f[:7, ::-1]
    out, rep = repair(_clone(pipe, faces=f), dx=1e-4)
    assert rep.flipped_faces == 7
    assert out.volume() == pytest.approx(pipe.volume())


def test_inverted_mesh(pipe):
    out, rep = repair(_clone(pipe, faces=pipe.faces[:, ::-1].copy()), dx=1e-4)
    assert rep.inverted and out.volume() > 0


def test_duplicate_vertices_and_faces(pipe):
    tri = pipe.triangles.reshape(-1, 3)
    soup = _clone(pipe, vertices=tri, faces=np.arange(len(tri)).reshape(-1, 3))
    soup = _clone(soup, faces=np.concatenate([soup.faces, soup.faces[:3]]),
                  group=np.concatenate([pipe.group, pipe.group[:3]]))
    out, rep = repair(soup, dx=1e-4)
    assert rep.merged_vertices == len(tri) - len(pipe.vertices)
    assert rep.duplicate_faces == 3
    assert out.volume() == pytest.approx(pipe.volume())


def test_degenerate_face_removed(pipe):
    f = np.concatenate([pipe.faces, [[0, 0, 1]]])
    out, rep = repair(_clone(pipe, faces=f, group=np.concatenate([pipe.group, [3]])), dx=1e-4)
    assert rep.degenerate_faces == 1 and len(out.faces) == len(pipe.faces)


def test_small_hole_filled_tags_kept(pipe):
    k = int(np.flatnonzero(pipe.group == 3)[0])
    keep = np.arange(len(pipe.faces)) != k
    out, rep = repair(_clone(pipe, faces=pipe.faces[keep], group=pipe.group[keep]), dx=1e-4)
    assert rep.holes_filled == 1 and rep.watertight
    assert out.volume() == pytest.approx(pipe.volume(), rel=1e-12)
    assert set(np.unique(out.group)) == {1, 2, 3}


def test_large_hole_refused_with_location(pipe):
    keep = pipe.group != 2  # the whole outlet disc is missing
    with pytest.raises(RepairError, match=r"boundary loop.*centre \(.*, 0\.002\) m, size 0\.002 m"):
        repair(_clone(pipe, faces=pipe.faces[keep], group=pipe.group[keep]), dx=1e-4)


def test_non_manifold_edge_refused(pipe):
    f0 = pipe.faces[0]
    v = np.concatenate([pipe.vertices, [[0.0, 0.0, 5e-3]]])
    extra = np.array([[f0[0], f0[1], len(v) - 1]])
    f = np.concatenate([pipe.faces, extra])
    with pytest.raises(RepairError, match="non-manifold"):
        repair(_clone(pipe, vertices=v, faces=f, group=np.concatenate([pipe.group, [3]])), dx=1e-4)


def test_mm_declared_as_m_refused(pipe):
    with pytest.raises(RepairError, match="declare unit: mm"):
        repair(pipe.scaled(1e3), dx=1e-4)   # 2 mm pipe written in mm, read as m


def test_stl_roundtrip_keeps_tags(pipe, tmp_path):
    write_patched_stl(tmp_path / "p.stl", pipe, unit="mm")
    back = read_patched_stl(tmp_path / "p.stl")
    assert back.names == pipe.names
    assert np.array_equal(np.bincount(back.group), np.bincount(pipe.group))
    assert back.volume() == pytest.approx(pipe.volume(), rel=1e-6)
