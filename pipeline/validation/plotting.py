"""Small matplotlib helpers shared by the validation cases (Agg backend, atomic PNG)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from solver.io import atomic_path  # noqa: E402


def save(fig, path) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)


def series_plot(path, title, xlabel, ylabel, curves, logy=False):
    """``curves``: list of (x, y, label, style)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for x, y, label, style in curves:
        ax.plot(x, y, style, label=label)
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    save(fig, path)
