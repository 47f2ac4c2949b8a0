"""Eulerian time statistics on a stationary grid (paper section 3, Figs 8, 9, 14).

Particle quantities are projected on grid nodes by SPH Shepard interpolation

    f(g) = sum_j f_j W(|g - x_j|, h) V_j / sum_j W(|g - x_j|, h) V_j

(quintic kernel of eq 2, h = ``h_over_dx`` dx, support 3 h) over the fluid particles
of the selected phases, each snapshot in turn; per node the time mean and RMS
(Welford: a steady field has exactly zero RMS) of the axial, radial and
circumferential velocity, pressure and density are accumulated. The liquid volume
fraction is alpha_l(g) = sum_{liquid} W V / sum_{all fluid} W V. Turbulent intensity
u' / U_ref with u' = sqrt((u_z'^2 + u_r'^2 + u_theta'^2) / 3) and U_ref a given bulk
velocity (default: the largest |mean u_z| on the grid). The recirculation zone is
delimited by the contour of zero mean axial velocity.

Two grids: a Cartesian *plane* (3D: nodes on the plane x[normal] = offset, the 3D
kernel distance is used; 2D: the domain) and *crowns* (r, z) around the axis, where the
distance is measured in the (r, z) half-plane so each node averages the ring around
the axis (crown).
"""

from __future__ import annotations

import time as _time

import numba as nb
import numpy as np
from scipy.spatial import cKDTree

from solver.kernels import QUINTIC_NORM, quintic_w

from .common import Axis, fluid_mask, h5_atomic, iter_snapshots, new_figure, savefig_atomic, volume_of

QUANTITIES = ("u_z", "u_r", "u_theta", "p", "rho")


@nb.njit(cache=True)
def _w_many(r, h, norm):
    out = np.empty(len(r))
    for i in range(len(r)):
        out[i] = quintic_w(r[i], h, norm)
    return out


class Welford:
    """Running mean and variance per node; NaN samples (no particle near) skipped."""

    def __init__(self, shape):
        self.n = np.zeros(shape, np.int64)
        self.mean = np.zeros(shape)
        self.m2 = np.zeros(shape)

    def add(self, f):
        ok = np.isfinite(f)
        self.n[ok] += 1
        d = np.where(ok, f - self.mean, 0.0)
        self.mean[ok] += d[ok] / self.n[ok]
        self.m2[ok] += (d * (np.where(ok, f, 0.0) - self.mean))[ok]

    def result(self):
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(self.n > 0, self.mean, np.nan)
            rms = np.where(self.n > 0, np.sqrt(np.maximum(self.m2, 0.0) / np.maximum(self.n, 1)), np.nan)
        return mean, rms


def shepard(nodes: np.ndarray, pts: np.ndarray, vol: np.ndarray, values: dict, h: float,
            dim_k: int, weights_mask: np.ndarray | None = None):
    """Shepard-interpolated ``values`` (name -> (N,)) at ``nodes`` and, when
    ``weights_mask`` is given, the fraction sum_{mask} W V / sum W V. NaN where no particle."""
    support = 3.0 * h
    tn, tp = cKDTree(nodes), cKDTree(pts)
    d = tn.sparse_distance_matrix(tp, support, output_type="coo_matrix")
    w = _w_many(d.data, h, QUINTIC_NORM[dim_k] / h**dim_k) * vol[d.col]
    den = np.bincount(d.row, w, len(nodes))
    out = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        for k, f in values.items():
            out[k] = np.where(den > 0, np.bincount(d.row, w * f[d.col], len(nodes)) / den, np.nan)
        if weights_mask is not None:
            out["alpha_l"] = np.where(den > 0, np.bincount(d.row, w * weights_mask[d.col], len(nodes)) / den,
                                      np.nan)
    return out


def _zero_contours(xc, yc, field):
    import contourpy
    f = np.where(np.isfinite(field), field, np.nan)
    if not np.isfinite(f).any() or np.nanmin(f) > 0 or np.nanmax(f) < 0:
        return []
    gen = contourpy.contour_generator(xc, yc, f.T)
    return [np.asarray(line) for line in gen.lines(0.0)]


def write_average(rundir, out, *, axis: Axis = Axis(), phases=None, liquid_phase: int | None = 1,
                  plane_normal: int | None = 1, plane_offset: float = 0.0,
                  plane_cell: float | None = None, crown_cell: float | None = None,
                  bounds=None, h_over_dx: float = 1.0, u_ref: float | None = None,
                  png=None, **select) -> dict:
    """``airblast average``: time mean/RMS on the plane and crown grids into ``out``.

    ``bounds`` = ((lo...), (hi...)) of the domain box (default: the first snapshot's
    particle box); cells default to dx. Layout in docs/data-format.md."""
    tic = _time.perf_counter()
    grids, acc, n_snap = None, None, 0
    for path, ps, attrs in iter_snapshots(rundir, **select):
        dx = float(attrs["dx"])
        h = h_over_dx * dx
        dim = ps.dim
        if grids is None:
            lo, hi = (ps.x.min(0), ps.x.max(0)) if bounds is None else map(np.asarray, bounds)
            grids = {}
            pc = plane_cell or dx
            if dim == 3:
                ax = [k for k in range(3) if k != plane_normal]
            else:
                ax = list(range(dim))
            ea = [np.arange(lo[k], hi[k] + 0.5 * pc, pc) for k in ax]
            ca = [0.5 * (e[1:] + e[:-1]) for e in ea]
            mesh = np.meshgrid(*ca, indexing="ij")
            nodes = np.zeros((mesh[0].size, dim))
            for i, k in enumerate(ax):
                nodes[:, k] = mesh[i].ravel()
            if dim == 3:
                nodes[:, plane_normal] = plane_offset
            grids["plane"] = dict(nodes=nodes, shape=mesh[0].shape, centres=ca, edges=ea, axes=ax)
            if dim == 3:
                cc = crown_cell or dx
                r_all, z_all = axis.cylindrical(ps.x)
                er = np.arange(0.0, r_all.max() + 0.5 * cc, cc)
                ez = np.arange(z_all.min(), z_all.max() + 0.5 * cc, cc)
                cr, cz = 0.5 * (er[1:] + er[:-1]), 0.5 * (ez[1:] + ez[:-1])
                R, Z = np.meshgrid(cr, cz, indexing="ij")
                grids["crown"] = dict(nodes=np.stack([R.ravel(), Z.ravel()], 1), shape=R.shape,
                                      centres=[cr, cz], edges=[er, ez], axes=["r", "z"])
            acc = {g: {q: Welford(len(grids[g]["nodes"])) for q in QUANTITIES + ("alpha_l",)} for g in grids}
        sel = fluid_mask(ps)
        x, v = ps.x[sel], ps.v[sel]
        vol = volume_of(ps)[sel]
        r, z, uz, ur, ut = axis.cylindrical(x, v)
        liq = (ps.phase[sel] == liquid_phase).astype(float) if liquid_phase is not None else None
        use = np.ones(len(x), bool) if phases is None else np.isin(ps.phase[sel], np.atleast_1d(phases))
        vals = dict(u_z=uz, u_r=ur, u_theta=ut, p=ps.p[sel], rho=ps.rho[sel])
        for g, spec in grids.items():
            pts = x if g == "plane" else np.stack([r, z], 1)
            dk = dim if g == "plane" else 2
            res = shepard(spec["nodes"], pts[use], vol[use], {k: a[use] for k, a in vals.items()}, h, dk)
            if liq is not None:
                res["alpha_l"] = shepard(spec["nodes"], pts, vol, {"l": liq}, h, dk)["l"]
            for q, f in res.items():
                acc[g][q].add(f)
        n_snap += 1
    if grids is None:
        raise FileNotFoundError(f"no snapshot selected in {rundir}")
    summary = {"n_snapshots": n_snap}
    with h5_atomic(out) as h5:
        h5.attrs.update(n_snapshots=n_snap, h_over_dx=h_over_dx, axis=axis.axis,
                        axis_center=list(axis.center))
        for g, spec in grids.items():
            grp = h5.create_group(g)
            for i, (c, e) in enumerate(zip(spec["centres"], spec["edges"])):
                grp[f"centres_{i}"], grp[f"edges_{i}"] = c, e
            grp.attrs["axes"] = [str(a) for a in spec["axes"]]
            var = 0.0
            means = {}
            for q, wf in acc[g].items():
                mean, rms = wf.result()
                means[q] = mean.reshape(spec["shape"])
                grp[f"mean/{q}"] = means[q]
                grp[f"rms/{q}"] = rms.reshape(spec["shape"])
                if q in ("u_z", "u_r", "u_theta"):
                    var = var + rms**2
            grp["n_samples"] = acc[g]["u_z"].n.reshape(spec["shape"])
            uref = u_ref if u_ref else float(np.nanmax(np.abs(means["u_z"]))) if np.isfinite(means["u_z"]).any() else 1.0
            ti = (np.sqrt(var / 3.0) / (uref if uref > 0 else 1.0)).reshape(spec["shape"])
            grp["turbulent_intensity"] = ti
            grp["turbulent_intensity"].attrs["u_ref"] = uref
            if len(spec["centres"]) == 2:
                lines = _zero_contours(spec["centres"][0], spec["centres"][1], means["u_z"])
                cg = grp.create_group("uz0_contour")
                for k, line in enumerate(lines):
                    cg[f"line_{k}"] = line
                summary[f"{g}_uz0_lines"] = len(lines)
                spec["lines"], spec["means"], spec["ti"] = lines, means, ti
    if png is not None:
        gs = [g for g in grids if len(grids[g]["centres"]) == 2]
        fig, axs = new_figure(len(gs), 2, figsize=(11, 3.6 * len(gs)), squeeze=False)
        for row, g in enumerate(gs):
            spec = grids[g]
            ca, cb = spec["centres"]
            for col, (f, lab) in enumerate([(spec["means"]["u_z"], "mean u_z [m/s]"),
                                            (spec["ti"], "u'/U_ref")]):
                a = axs[row, col]
                im = a.pcolormesh(ca, cb, f.T, shading="nearest")
                fig.colorbar(im, ax=a, label=lab)
                for line in spec["lines"]:
                    a.plot(line[:, 0], line[:, 1], "k-", lw=1)
                a.set_title(f"{g}: {lab}")
        savefig_atomic(fig, png)
    summary["wall_s"] = _time.perf_counter() - tic
    return summary
