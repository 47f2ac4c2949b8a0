"""PNG previews: the y ~ 0 mid-plane slice of a particle set coloured by kind,
phase and patch group, or of a patch-tagged surface mesh coloured by patch."""

from __future__ import annotations



import numpy as np


def _fig():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    from solver.io import atomic_path
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)


def particles_png(path, x, kind, phase, group, dx: float, title: str = "") -> None:
    plt = _fig()
    sel = np.abs(x[:, 1]) < 0.5 * dx + 1e-12
    if not sel.any():
        yc = x[np.argmin(np.abs(x[:, 1])), 1]
        sel = np.abs(x[:, 1] - yc) < 0.5 * dx
    fig, axs = plt.subplots(1, 3, figsize=(15, 5.5), sharey=True)
    for ax, val, name in zip(axs, (kind, phase, group), ("kind (0 fluid 1 wall 2 buffer 3 marker)", "phase", "group (patch)")):
        sc = ax.scatter(x[sel, 0] * 1e3, x[sel, 2] * 1e3, c=val[sel], s=2, cmap="tab10", vmin=0, vmax=9, linewidths=0)
        ax.set_title(name)
        ax.set_xlabel("x [mm]")
        ax.set_aspect("equal")
    axs[0].set_ylabel("z [mm]")
    fig.colorbar(sc, ax=axs, shrink=0.7)
    fig.suptitle(title or f"mid-plane slice |y| < dx/2, {int(sel.sum())} particles")
    _save(fig, path)
    plt.close(fig)


def mesh_png(path, mesh, title: str = "") -> None:
    """Triangles cut by the plane y = 0, drawn in (x, z), coloured by patch."""
    plt = _fig()
    t = mesh.triangles
    y = t[:, :, 1]
    cut = (y.min(1) <= 0) & (y.max(1) >= 0)
    fig, ax = plt.subplots(figsize=(7, 7))
    cmap = plt.get_cmap("tab10")
    for g in np.unique(mesh.group[cut]):
        segs = []
        for tri in t[cut & (mesh.group == g)]:
            pts = []
            for a, b in ((0, 1), (1, 2), (2, 0)):
                ya, yb = tri[a, 1], tri[b, 1]
                if (ya <= 0 <= yb or yb <= 0 <= ya) and ya != yb:
                    s = ya / (ya - yb)
                    pts.append(tri[a] + s * (tri[b] - tri[a]))
            if len(pts) >= 2:
                segs.append((pts[0], pts[1]))
        for k, (p, q) in enumerate(segs):
            ax.plot([p[0] * 1e3, q[0] * 1e3], [p[2] * 1e3, q[2] * 1e3], color=cmap(int(g) % 10), lw=1,
                    label=mesh.names[g - 1] if (k == 0 and 0 < g <= len(mesh.names)) else None)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(title or "surface patches, section y = 0")
    _save(fig, path)
    plt.close(fig)
