"""SI quantities in scene files: a plain number is SI; a string "value unit" is
converted, and a unit of the wrong dimension is refused (e.g. "5 m/s" for a length)."""

from __future__ import annotations

import re

#: dimension -> {unit spelling: factor to SI}
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6},
    "velocity": {"m/s": 1.0, "mm/s": 1e-3, "km/h": 1 / 3.6},
    "density": {"kg/m3": 1.0, "kg/m^3": 1.0, "g/cm3": 1e3, "g/cm^3": 1e3},
    "viscosity": {"Pa s": 1.0, "Pa.s": 1.0, "mPa s": 1e-3, "mPa.s": 1e-3, "uPa s": 1e-6, "uPa.s": 1e-6},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "bar": 1e5},
    "surface_tension": {"N/m": 1.0, "mN/m": 1e-3, "g/s2": 1e-3, "g/s^2": 1e-3},
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9},
    "acceleration": {"m/s2": 1.0, "m/s^2": 1.0},
    "kinematic_viscosity": {"m2/s": 1.0, "m^2/s": 1.0},
}

SI_NAME = {"length": "m", "velocity": "m/s", "density": "kg/m^3", "viscosity": "Pa s",
           "pressure": "Pa", "surface_tension": "N/m", "time": "s", "acceleration": "m/s^2",
           "kinematic_viscosity": "m^2/s"}

_QTY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def to_si(value, dimension: str) -> float:
    """Convert ``value`` (number = SI, or "number unit") of ``dimension`` to SI."""
    if isinstance(value, bool):
        raise ValueError(f"expected a {dimension} in {SI_NAME[dimension]}, got a boolean")
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        m = _QTY.match(value)
        if m:
            number, unit = float(m.group(1)), m.group(2)
            if unit == "":
                return number
            table = UNITS[dimension]
            if unit in table:
                return number * table[unit]
            for dim_name, other in UNITS.items():
                if unit in other:
                    raise ValueError(f"unit {unit!r} is a {dim_name.replace('_', ' ')}, expected a "
                                     f"{dimension.replace('_', ' ')} (e.g. {', '.join(table)})")
            raise ValueError(f"unknown unit {unit!r} for a {dimension.replace('_', ' ')}; "
                             f"use one of {', '.join(table)} or a plain number in {SI_NAME[dimension]}")
    raise ValueError(f"expected a {dimension.replace('_', ' ')} (number in {SI_NAME[dimension]} "
                     f"or a string like '1 {next(iter(UNITS[dimension]))}'), got {value!r}")
