"""Axial and angular momentum flux of gas and liquid through slices along the axis
(paper section 8, Figs 15-16).

Through the plane z = z_k, the flux of axial momentum int rho u_z^2 dA and of angular
momentum int rho r u_theta u_z dA are estimated from the particles in the slab
|z - z_k| <= delta / 2 (default delta = dx) as

    F_z(z_k) = sum_j m_j u_z,j^2 / delta      [N]
    F_L(z_k) = sum_j m_j r_j u_theta,j u_z,j / delta   [N m]

(the slab integral of rho u_z u divided by its thickness), per phase, then averaged
over the snapshots. Slices every ``spacing`` (paper: 1 mm).
"""

from __future__ import annotations

import time as _time

import numpy as np

from .common import Axis, fluid_mask, h5_atomic, iter_snapshots, new_figure, savefig_atomic


def slice_fluxes(x, v, m, z_slices, delta, axis: Axis):
    """(axial flux, angular flux) through each slice for the given particles."""
    r, z, uz, ur, ut = axis.cylindrical(x, v)
    k = np.rint((z - z_slices[0]) / (z_slices[1] - z_slices[0] if len(z_slices) > 1 else 1.0)).astype(np.int64)
    ok = (k >= 0) & (k < len(z_slices))
    ok &= np.abs(z - z_slices[np.clip(k, 0, len(z_slices) - 1)]) <= 0.5 * delta
    fz = np.bincount(k[ok], m[ok] * uz[ok] ** 2, len(z_slices)) / delta
    fl = np.bincount(k[ok], m[ok] * r[ok] * ut[ok] * uz[ok], len(z_slices)) / delta
    return fz, fl


def write_momentum(rundir, out, *, z_min: float, z_max: float, spacing: float = 1e-3,
                   delta: float | None = None, axis: Axis = Axis(), png=None, **select) -> dict:
    """``airblast momentum``: time-mean fluxes per phase into ``out`` (HDF5) and a PNG."""
    tic = _time.perf_counter()
    zs = np.arange(z_min, z_max + 0.5 * spacing, spacing)
    acc, S = {}, 0
    for path, ps, attrs in iter_snapshots(rundir, **select):
        d = float(attrs["dx"]) if delta is None else delta
        if d > spacing:
            raise ValueError("slab thickness delta must not exceed the slice spacing")
        for ph in np.unique(ps.phase[fluid_mask(ps)]):
            sel = fluid_mask(ps, int(ph))
            fz, fl = slice_fluxes(ps.x[sel], ps.v[sel], ps.m[sel], zs, d, axis)
            a = acc.setdefault(int(ph), [np.zeros(len(zs)), np.zeros(len(zs))])
            a[0] += fz
            a[1] += fl
        S += 1
    with h5_atomic(out) as h5:
        h5["z"] = zs
        h5["z"].attrs["unit"] = "m"
        for ph, (fz, fl) in acc.items():
            g = h5.create_group(f"phase_{ph}")
            g["axial_flux"], g["angular_flux"] = fz / S, fl / S
            g["axial_flux"].attrs["unit"], g["angular_flux"].attrs["unit"] = "N", "N m"
        h5.attrs.update(n_snapshots=S, spacing=spacing)
    if png is not None:
        fig, (a1, a2) = new_figure(1, 2, figsize=(10, 4))
        for ph, (fz, fl) in acc.items():
            a1.plot(zs * 1e3, fz / S, "o-", label=f"phase {ph}")
            a2.plot(zs * 1e3, fl / S, "o-", label=f"phase {ph}")
        a1.set_xlabel("z [mm]"), a1.set_ylabel("axial momentum flux [N]"), a1.legend()
        a2.set_xlabel("z [mm]"), a2.set_ylabel("angular momentum flux [N m]")
        savefig_atomic(fig, png)
    return dict(n_snapshots=S, n_slices=len(zs), wall_s=_time.perf_counter() - tic)
