"""Smooth switch-on of a forcing (gravity, inlet velocity) over a time t_d."""

from __future__ import annotations

import math


def ramp_factor(t: float, td: float | None) -> float:
    """f = [sin((t / t_d - 1/2) pi) + 1] / 2 for t < t_d, else 1 (Adami et al. 2012
    sec. 6, as in PySPH's hydrostatic_tank): zero slope at both ends, so the switch-on
    sends no acoustic step into a weakly compressible fluid."""
    if td is None or t >= td:
        return 1.0
    return 0.5 * (math.sin((t / td - 0.5) * math.pi) + 1.0)
