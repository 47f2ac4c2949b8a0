"""Velocity and pressure probes: Shepard-interpolated from fluid particles at fixed
points every ``probe_every`` steps, written to ``RUNDIR/probes.h5`` (datasets
``time`` (T,), ``x`` (P, dim), ``v`` (T, P, dim), ``p`` (T, P); docs/data-format.md).

The series is rewritten atomically at every snapshot and checkpoint; a restart keeps
the samples up to the checkpoint's time, so it continues exactly. In a distributed run
each rank sums the kernel weights of its own fluid particles, the sums are added over
ranks, and rank 0 writes the file.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
from scipy.spatial import cKDTree

from .io import atomic_path
from .parallel.comm import SerialComm
from .particles import Kind, ParticleSet


class Probes:
    def __init__(self, points, radius: float, kernel_w, h: float, norm: float, comm=None):
        self.comm = SerialComm() if comm is None else comm
        self.x = np.atleast_2d(np.asarray(points, float))
        self.radius, self.w, self.h, self.norm = radius, kernel_w, h, norm
        self.t: list[float] = []
        self.v: list[np.ndarray] = []
        self.p: list[np.ndarray] = []

    def sample(self, ps: ParticleSet, t: float) -> None:
        fl = np.nonzero(ps.kind == Kind.FLUID)[0]
        # per probe: sum w, sum w v, sum w p (columns 0, 1..dim, dim + 1)
        sums = np.zeros((len(self.x), ps.dim + 2))
        if fl.size:
            tree = cKDTree(ps.x[fl])
            for q, nbrs in enumerate(tree.query_ball_point(self.x, self.radius)):
                if not nbrs:
                    continue
                j = fl[nbrs]
                r = np.linalg.norm(ps.x[j] - self.x[q], axis=1)
                w = np.array([self.w(float(ri), self.h, self.norm) for ri in r])
                sums[q] = w.sum(), *(w[:, None] * ps.v[j]).sum(0), (w * ps.p[j]).sum()
        sums = self.comm.allreduce(sums, "sum")
        sw = sums[:, 0]
        v = np.full((len(self.x), ps.dim), np.nan)
        p = np.full(len(self.x), np.nan)
        has = sw > 0
        v[has] = sums[has, 1:1 + ps.dim] / sw[has, None]
        p[has] = sums[has, -1] / sw[has]
        self.t.append(float(t))
        self.v.append(v)
        self.p.append(p)

    def write(self, rundir) -> None:
        if self.comm.rank != 0:
            return
        with atomic_path(Path(rundir) / "probes.h5") as tmp:
            with h5py.File(tmp, "w") as h5:
                h5["time"] = np.asarray(self.t)
                h5["x"] = self.x
                dim = self.x.shape[1]
                h5["v"] = np.asarray(self.v).reshape(len(self.t), len(self.x), dim)
                h5["p"] = np.asarray(self.p).reshape(len(self.t), len(self.x))
                h5["v"].attrs["unit"] = "m/s"
                h5["p"].attrs["unit"] = "Pa"

    def resume(self, rundir, t_max: float) -> None:
        """Reload the series of a run up to (and including) time t_max."""
        f = Path(rundir) / "probes.h5"
        if not f.exists():
            return
        with h5py.File(f, "r") as h5:
            t = h5["time"][...]
            keep = t <= t_max * (1 + 1e-14)
            self.t = t[keep].tolist()
            self.v = list(h5["v"][...][keep])
            self.p = list(h5["p"][...][keep])
