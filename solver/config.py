"""Typed solver parameters: small frozen dataclasses, no YAML here."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .neighbours import Box


@dataclass(frozen=True)
class PhaseTable:
    """Per-phase material data as arrays indexed by the particle ``phase``."""

    names: tuple[str, ...]
    rho0: np.ndarray
    mu: np.ndarray
    gamma: np.ndarray
    c: np.ndarray
    p_back: np.ndarray
    sigma: np.ndarray

    @classmethod
    def from_rows(cls, rows: list[dict]) -> "PhaseTable":
        col = lambda k: np.array([float(r[k]) for r in rows], dtype=np.float64)
        return cls(tuple(r["name"] for r in rows), col("rho0"), col("mu"), col("gamma"),
                   col("c"), col("p_back"), col("sigma"))


@dataclass(frozen=True)
class ShiftingParams:
    A: float = 0.2
    n: int = 4
    max_displacement: float = 0.1  # in dx
    velocity_correction: bool = True


@dataclass(frozen=True)
class SolverConfig:
    dim: int
    dx: float
    h: float
    box: Box
    phases: PhaseTable
    t_end: float
    output_interval: float
    kernel: str = "quintic"
    viscosity: bool = True
    viscosity_model: str = "cleary"  # eq 5b (paper) | "morris" (Morris et al. 1997)
    density: str = "summation"  # eq 3 (paper) | "continuity" (delta-SPH)
    delta: float = 0.1  # delta-SPH diffusion coefficient (continuity density only)
    gravity: tuple[float, ...] | None = None
    surface_tension: bool = False
    shifting: ShiftingParams | None = None
    C: tuple[float, float, float, float] = (0.5, 0.25, 0.25, 0.5)  # eq 9
    dt_fixed: float | None = None
    dt_collapse: float = 1e-4
    checkpoint_every: int = 500
    keep_checkpoints: int = 2
    sort_every: int = 20
    output_fields: tuple[str, ...] = field(default_factory=tuple)
    #: per wall group (``extra['group']`` of wall particles): True = slip, False = no-slip
    wall_slip: tuple[bool, ...] = field(default_factory=tuple)
