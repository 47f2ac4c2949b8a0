"""Cross-spectral densities of probe signals and slice-averaged spray quantities
(paper sections 6, 7, 9; Figs 10, 12, 13, 20).

Probe series are read from ``RUNDIR/probes.h5`` (datasets ``time`` (T,), ``x`` (P, dim),
``v`` (T, P, dim); docs/data-format.md; the solver will write it later). The CSD of two
signals uses ``scipy.signal.csd`` over one Blackman-windowed segment (the whole
record, mean removed) zero padded to nfft >= fs / df, so the frequency grid has
spacing <= ``df`` (paper: 22-25 Hz); note zero padding interpolates the spectrum,
the true resolution stays ~ 1 / record length. Peaks: ``scipy.signal.find_peaks`` on
|CSD| above ``prominence`` x max.
"""

from __future__ import annotations

import time as _time
from pathlib import Path

import h5py
import numpy as np
from scipy import signal

from .common import Axis, h5_atomic, new_figure, savefig_atomic
from .droplets import droplet_tables, read_droplets


def csd(a: np.ndarray, b: np.ndarray, fs: float, df: float):
    """(f, Pab) with a Blackman window over the whole record and zero padding to df."""
    n = len(a)
    nfft = max(n, int(2 ** np.ceil(np.log2(fs / df))))
    return signal.csd(a, b, fs=fs, window="blackman", nperseg=n, noverlap=0, nfft=nfft,
                      detrend="constant", scaling="density")


def peaks(f, P, prominence: float = 0.1, max_peaks: int = 5):
    """Frequencies of the largest peaks of |P| (prominence relative to max |P|)."""
    mag = np.abs(P)
    idx, props = signal.find_peaks(mag, prominence=prominence * mag.max() if mag.max() > 0 else None)
    idx = idx[np.argsort(mag[idx])[::-1]][:max_peaks]
    return f[idx], mag[idx]


def read_probes(rundir):
    with h5py.File(Path(rundir) / "probes.h5", "r") as h5:
        return h5["time"][...], h5["x"][...], h5["v"][...]


def slice_series(tables, z_edges, axis: Axis = Axis()):
    """Per snapshot and axial slice (paper: 200 um): droplet count and SMD of the
    detached droplets; returns (time (S,), count (S, nz), smd (S, nz), NaN where empty)."""
    times, cnt, smd = [], [], []
    for tab in tables:
        det = tab.detached
        _, z = axis.cylindrical(tab.centroid[det]) if det.any() else (None, np.zeros(0))
        D = tab.diameter[det]
        c = np.histogram(z, z_edges)[0].astype(float)
        d3 = np.histogram(z, z_edges, weights=D**3)[0]
        d2 = np.histogram(z, z_edges, weights=D**2)[0]
        times.append(tab.time)
        cnt.append(c)
        with np.errstate(invalid="ignore", divide="ignore"):
            smd.append(np.where(d2 > 0, d3 / d2, np.nan))
    return np.array(times), np.array(cnt), np.array(smd)


def write_spectra(rundir, out, *, df: float = 25.0, pairs=None, z_edges=None, droplets=None,
                  axis: Axis = Axis(), component: int | None = None, png=None, **droplet_kw) -> dict:
    """``airblast spectra``: probe CSDs (axial velocity component by default) for the
    probe ``pairs`` (default all i < j, and i == j auto-spectra) and, when ``z_edges``
    is given, the CSD map between SMD and droplet concentration per axial slice."""
    tic = _time.perf_counter()
    comp = axis.axis if component is None else component
    summary = {}
    with h5_atomic(out) as h5:
        h5.attrs["df_requested"] = df
        pfile = Path(rundir) / "probes.h5"
        if pfile.exists():
            t, xp, v = read_probes(rundir)
            fs = 1.0 / np.mean(np.diff(t))
            P = v.shape[1]
            pairs = pairs or [(i, j) for i in range(P) for j in range(i, P)]
            g = h5.create_group("probes")
            g["x"] = xp
            found = {}
            for i, j in pairs:
                f, Pij = csd(v[:, i, comp], v[:, j, comp], fs, df)
                pk, mag = peaks(f, Pij)
                s = g.create_group(f"csd_{i}_{j}")
                s["f"], s["abs"], s["phase"] = f, np.abs(Pij), np.angle(Pij)
                s["peaks_f"], s["peaks_abs"] = pk, mag
                found[f"{i}_{j}"] = pk.tolist()
            summary["probe_peaks"] = found
            if png is not None:
                fig, ax = new_figure(figsize=(6, 4))
                for i, j in pairs:
                    s = g[f"csd_{i}_{j}"]
                    ax.semilogy(s["f"][...], s["abs"][...], label=f"probes {i},{j}")
                ax.set_xlabel("f [Hz]"), ax.set_ylabel("|CSD|"), ax.legend()
                savefig_atomic(fig, Path(png).with_name(Path(png).stem + "_probes.png"))
        if z_edges is not None:
            tables = read_droplets(droplets) if droplets else droplet_tables(rundir, **droplet_kw)
            tm, cnt, smd = slice_series(tables, np.asarray(z_edges), axis)
            fs = 1.0 / np.mean(np.diff(tm))
            rows, f = [], None
            for k in range(cnt.shape[1]):
                a, b = np.nan_to_num(smd[:, k]), cnt[:, k]
                f, Pk = csd(a, b, fs, df)
                rows.append(np.abs(Pk))
            g = h5.create_group("spray")
            g["z_edges"], g["f"], g["csd_smd_concentration"] = z_edges, f, np.array(rows)
            g["time"], g["count"], g["smd"] = tm, cnt, smd
            if png is not None:
                fig, ax = new_figure(figsize=(6, 4))
                ax.pcolormesh(f, 0.5 * (np.asarray(z_edges[1:]) + z_edges[:-1]) * 1e3, np.array(rows),
                              shading="nearest")
                ax.set_xlabel("f [Hz]"), ax.set_ylabel("z [mm]")
                savefig_atomic(fig, png)
    summary["wall_s"] = _time.perf_counter() - tic
    return summary
