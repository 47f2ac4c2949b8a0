"""Run directories on disk: HDF5 snapshots, the XDMF series, atomic checkpoints.

Layout (``docs/data-format.md``)::

    RUNDIR/scene.yaml                  resolved scene (defaults filled) + code version
    RUNDIR/snapshots/snap_<step:08d>.h5
    RUNDIR/run.xdmf                    time series for ParaView
    RUNDIR/checkpoints/ckpt_<step:08d>.h5

Every file is written to a temporary name in the same directory, flushed, fsynced
and renamed, so a killed process never leaves a half file under a final name.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from pathlib import Path
from typing import Iterator

import h5py
import numpy as np

from . import __version__
from .particles import CORE_FIELDS, UNITS, ParticleSet

SNAP_RE = re.compile(r"snap_(\d{8})\.h5$")
CKPT_RE = re.compile(r"ckpt_(\d{8})\.h5$")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_json_atomic(path: str | os.PathLike, obj) -> None:
    write_text_atomic(path, json.dumps(obj, indent=2, sort_keys=False, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def _write_fields(h5: h5py.File, ps: ParticleSet, names) -> None:
    for name in names:
        arr = getattr(ps, name) if name in CORE_FIELDS else ps.extra[name]
        ds = h5.create_dataset(name, data=arr)
        ds.attrs["unit"] = UNITS.get(name, "")


def write_snapshot(path, ps: ParticleSet, *, time: float, step: int, dx: float,
                   extra_fields=(), scene_yaml: str | None = None, attrs: dict | None = None) -> None:
    """One output time: the core fields of the data layout plus ``extra_fields``;
    ``attrs`` are stored as JSON strings (e.g. ``boundary_mass``)."""
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as h5:
            _write_fields(h5, ps, list(CORE_FIELDS) + [f for f in extra_fields if f in ps.extra])
            h5.attrs.update({"time": float(time), "step": int(step), "dx": float(dx),
                             "dim": int(ps.dim), "n_particles": int(ps.n),
                             "next_id": int(ps.next_id), "code_version": __version__})
            if scene_yaml is not None:
                h5.attrs["scene"] = scene_yaml
            for k, v in (attrs or {}).items():
                h5.attrs[k] = json.dumps(v)


def read_snapshot(path, fields=None) -> tuple[ParticleSet, dict]:
    """Read a snapshot (or checkpoint). Missing optional core fields (``p``, ``vol``)
    are filled so hand-written files with ``id x v m rho phase kind`` work."""
    with h5py.File(path, "r") as h5:
        attrs = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in h5.attrs.items()}
        dim = int(attrs.get("dim", h5["x"].shape[1]))
        data = {}
        for name in CORE_FIELDS:
            if name in h5 and (fields is None or name in fields or name in ("id", "x")):
                data[name] = h5[name][...]
        extra = {k: h5[k][...] for k in h5.keys() if k not in CORE_FIELDS
                 and isinstance(h5[k], h5py.Dataset) and (fields is None or k in fields)}
    n = len(data["id"])
    data.setdefault("v", np.zeros((n, dim)))
    data.setdefault("m", np.zeros(n))
    data.setdefault("rho", np.ones(n))
    data.setdefault("p", np.zeros(n))
    data.setdefault("vol", np.where(data["rho"] > 0, data["m"] / np.where(data["rho"] > 0, data["rho"], 1.0), 0.0))
    data.setdefault("phase", np.zeros(n, np.int8))
    data.setdefault("kind", np.zeros(n, np.int8))
    ps = ParticleSet(dim=dim, next_id=int(attrs.get("next_id", 0)), extra=extra, **data)
    return ps, attrs


def snapshot_path(rundir, step: int) -> Path:
    return Path(rundir) / "snapshots" / f"snap_{step:08d}.h5"


def list_snapshots(rundir) -> list[Path]:
    """Snapshot files of a run directory in step order (temporary files ignored)."""
    d = Path(rundir) / "snapshots"
    if not d.is_dir():
        return []
    return sorted(p for p in d.iterdir() if SNAP_RE.match(p.name))


#: a snapshot's <Grid> element by path, with the file's (mtime, size) it was made from:
#: write_xdmf runs after every output, and reopening every earlier snapshot each time
#: made the outputs of a run cost O(snapshots^2)
_GRID_CACHE: dict[Path, tuple[tuple[int, int], str]] = {}


def write_xdmf(rundir) -> None:
    """Rewrite ``run.xdmf`` listing every snapshot as one ParaView time series."""
    rundir = Path(rundir)
    grids = []
    for snap in list_snapshots(rundir):
        st = snap.stat()
        stamp = (st.st_mtime_ns, st.st_size)
        hit = _GRID_CACHE.get(snap.resolve())
        if hit is not None and hit[0] == stamp:
            grids.append(hit[1])
            continue
        with h5py.File(snap, "r") as h5:
            t, n, dim = float(h5.attrs["time"]), int(h5["id"].shape[0]), int(h5.attrs["dim"])
            names = [k for k in h5.keys() if isinstance(h5[k], h5py.Dataset)]
            shapes = {k: h5[k].shape for k in names}
        rel = f"snapshots/{snap.name}"
        geom = {1: "X", 2: "XY", 3: "XYZ"}[dim]
        if dim == 1:
            geo = f'<DataItem Dimensions="{n}" Format="HDF" NumberType="Float" Precision="8">{rel}:/x</DataItem>'
        else:
            geo = f'<DataItem Dimensions="{n} {dim}" Format="HDF" NumberType="Float" Precision="8">{rel}:/x</DataItem>'
        attrs = []
        for k in names:
            if k == "x":
                continue
            shp = shapes[k]
            kind_ = "Vector" if len(shp) == 2 else "Scalar"
            if len(shp) == 2 and shp[1] != 3:
                kind_ = "Matrix"
            dims = " ".join(str(s) for s in shp)
            num = "Int" if k in ("id", "phase", "kind", "group") else "Float"
            prec = {"id": 8, "phase": 1, "kind": 1}.get(k, 8 if num == "Float" else 4)
            attrs.append(f'<Attribute Name="{k}" AttributeType="{kind_}" Center="Node">'
                         f'<DataItem Dimensions="{dims}" Format="HDF" NumberType="{num}" '
                         f'Precision="{prec}">{rel}:/{k}</DataItem></Attribute>')
        grid = (f'<Grid Name="snap" GridType="Uniform"><Time Value="{t!r}"/>'
                f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>'
                f'<Geometry GeometryType="{geom}">{geo}</Geometry>' + "".join(attrs) + "</Grid>")
        _GRID_CACHE[snap.resolve()] = (stamp, grid)
        grids.append(grid)
    xml = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0"><Domain>'
           '<Grid Name="run" GridType="Collection" CollectionType="Temporal">\n'
           + "\n".join(grids) + "\n</Grid></Domain></Xdmf>\n")
    write_text_atomic(rundir / "run.xdmf", xml)


def write_checkpoint(path, ps: ParticleSet, state: dict) -> None:
    """Everything needed to continue exactly: every particle array (incl. extra
    fields such as the accelerations) and the integrator ``state`` (time, step,
    dt, output bookkeeping), stored as JSON so floats round-trip exactly."""
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as h5:
            _write_fields(h5, ps, list(CORE_FIELDS) + list(ps.extra))
            h5.attrs.update({"dim": ps.dim, "next_id": int(ps.next_id),
                             "state": json.dumps(state), "code_version": __version__,
                             "time": float(state.get("time", 0.0)), "step": int(state.get("step", 0))})


def read_checkpoint(path) -> tuple[ParticleSet, dict]:
    ps, attrs = read_snapshot(path)
    return ps, json.loads(attrs["state"])


def latest_checkpoint(rundir) -> Path | None:
    d = Path(rundir) / "checkpoints"
    if not d.is_dir():
        return None
    found = sorted(p for p in d.iterdir() if CKPT_RE.match(p.name))
    return found[-1] if found else None
