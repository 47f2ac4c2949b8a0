"""Time-averaged spray maps on (r, z) crowns from the detached droplets (paper section 9,
eq 17, Figs 17-19, 21).

Per crown cell (r1..r2, z1..z2) of volume V_c = pi (r2^2 - r1^2) dz (3D; dr dz in 2D),
over the S snapshots, each detached droplet d counted in the cell of its centroid
with weight w_d (1, or |u_d| / mean |u| with ``weight="speed"``, the paper's
weighting of fast droplets that appear on fewer frames):

    concentration  n = sum w_d / (S V_c)                     [1/m^3]
    volume fraction alpha = sum w_d V_d / (S V_c)            [1]
    SMD = 6 sum w_d V_d / sum w_d S_d = sum w D^3 / sum w D^2  (eq 17)  [m]

with S_d = pi D_d^2 the surface of the volume-equivalent sphere. Eq 17 is printed as
sum V / sum S, which is D/6 for one sphere; the factor 6 makes SMD a diameter.
The axial profile SMD(z) sums numerator and denominator over r (Fig 21).
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from .common import Axis, h5_atomic, new_figure, savefig_atomic
from .droplets import droplet_tables, read_droplets


def spray_maps(tables, r_edges, z_edges, *, axis: Axis = Axis(), weight: str = "none"):
    """Accumulate the maps over an iterable of DropletTables (module docstring)."""
    r_edges, z_edges = np.asarray(r_edges, float), np.asarray(z_edges, float)
    shape = (len(r_edges) - 1, len(z_edges) - 1)
    cnt, vsum, d3, d2 = (np.zeros(shape) for _ in range(4))
    S, dim = 0, 3
    for tab in tables:
        S += 1
        dim = tab.dim
        det = tab.detached
        if not det.any():
            continue
        r, z = axis.cylindrical(tab.centroid[det])
        D, V = tab.diameter[det], tab.volume[det]
        if weight == "speed":
            sp = np.linalg.norm(tab.velocity[det], axis=1)
            w = sp / sp.mean() if sp.mean() > 0 else np.ones_like(sp)
        elif weight == "none":
            w = np.ones_like(D)
        else:
            raise ValueError(f"weight must be 'none' or 'speed', got {weight!r}")
        h = lambda q: np.histogram2d(r, z, bins=(r_edges, z_edges), weights=q)[0]
        cnt += h(w)
        vsum += h(w * V)
        d3 += h(w * D**3)
        d2 += h(w * D**2)
    dz = np.diff(z_edges)[None, :]
    vc = (math.pi * np.diff(r_edges**2)[:, None] * dz) if dim == 3 else np.diff(r_edges)[:, None] * dz
    with np.errstate(invalid="ignore", divide="ignore"):
        return dict(concentration=cnt / (max(S, 1) * vc), volume_fraction=vsum / (max(S, 1) * vc),
                    smd=np.where(d2 > 0, d3 / d2, np.nan),
                    smd_z=np.where(d2.sum(0) > 0, d3.sum(0) / d2.sum(0), np.nan),
                    n_snapshots=S, r_edges=r_edges, z_edges=z_edges)


def write_spray(rundir, out, *, r_edges, z_edges, droplets=None, axis: Axis = Axis(),
                weight: str = "none", png=None, **droplet_kw) -> dict:
    """``airblast spray``: maps into ``out`` (HDF5) and a PNG (Figs 17-19, 21)."""
    tic = _time.perf_counter()
    tables = read_droplets(droplets) if droplets else droplet_tables(rundir, **droplet_kw)
    res = spray_maps(tables, r_edges, z_edges, axis=axis, weight=weight)
    units = dict(concentration="1/m^3", volume_fraction="1", smd="m", smd_z="m", r_edges="m", z_edges="m")
    with h5_atomic(out) as h5:
        for k, u in units.items():
            h5[k] = res[k]
            h5[k].attrs["unit"] = u
        h5.attrs.update(n_snapshots=res["n_snapshots"], weight=weight)
    if png is not None:
        fig, axs = new_figure(2, 2, figsize=(11, 7))
        ze, re = res["z_edges"] * 1e3, res["r_edges"] * 1e3
        for a, k in zip(axs.flat[:3], ("volume_fraction", "concentration", "smd")):
            im = a.pcolormesh(ze, re, res[k], shading="flat")
            fig.colorbar(im, ax=a, label=k)
            a.set_xlabel("z [mm]"), a.set_ylabel("r [mm]")
        zc = 0.5 * (ze[1:] + ze[:-1])
        axs[1, 1].plot(zc, res["smd_z"] * 1e6, "o-")
        axs[1, 1].set_xlabel("z [mm]"), axs[1, 1].set_ylabel("SMD [um]")
        savefig_atomic(fig, png)
    return dict(n_snapshots=res["n_snapshots"], wall_s=_time.perf_counter() - tic)
