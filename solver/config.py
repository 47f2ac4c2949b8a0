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
    #: surface tension of each phase pair [N/m], symmetric, zero diagonal (CSF, eq 5d);
    #: default sigma_ab = max(sigma_a, sigma_b) for a != b
    sigma_pair: np.ndarray | None = None

    def __post_init__(self):
        if self.sigma_pair is None:
            s = np.maximum.outer(self.sigma, self.sigma)
            np.fill_diagonal(s, 0.0)
            object.__setattr__(self, "sigma_pair", s)
        sp = np.ascontiguousarray(self.sigma_pair, dtype=np.float64)
        k = len(self.names)
        if sp.shape != (k, k) or not np.array_equal(sp, sp.T) or np.any(np.diag(sp) != 0):
            raise ValueError(f"sigma_pair must be a symmetric ({k}, {k}) table with zero diagonal")
        object.__setattr__(self, "sigma_pair", sp)

    @classmethod
    def from_rows(cls, rows: list[dict], pairs: dict | None = None) -> "PhaseTable":
        """``pairs``: {(name_a, name_b): sigma} overriding the default pair table."""
        col = lambda k: np.array([float(r[k]) for r in rows], dtype=np.float64)
        names = tuple(r["name"] for r in rows)
        sigma = col("sigma")
        sp = np.maximum.outer(sigma, sigma)
        np.fill_diagonal(sp, 0.0)
        for (a, b), s in (pairs or {}).items():
            i, j = names.index(a), names.index(b)
            sp[i, j] = sp[j, i] = float(s)
        return cls(names, col("rho0"), col("mu"), col("gamma"), col("c"), col("p_back"), sigma, sp)


@dataclass(frozen=True)
class ShiftingParams:
    A: float = 0.2
    n: int = 4
    max_displacement: float = 0.1  # in dx
    velocity_correction: bool = True


@dataclass(frozen=True)
class PermeablePatch:
    """An inlet or outlet on an axis-aligned plane x[axis] = position; the marker normal
    is sign * e_axis and points into the domain (see solver.boundaries.permeable)."""

    name: str
    kind: int  # 0 inlet, 1 outlet
    axis: int
    sign: int
    position: float
    phase: int
    region_lo: tuple[float, ...]
    region_hi: tuple[float, ...]
    pressure: float = 0.0  # outlet pressure [Pa]
    damping_time: float = 1e-3  # time average of the characteristic references [s]
    #: 3D circular/annular face: centre on its axis, inner and outer radius [m]; patches
    #: sharing a plane (the nozzle's concentric inlets) are told apart by radius
    centre: tuple[float, ...] | None = None
    r_in: float = 0.0
    r_out: float | None = None
    ramp: float | None = None  # inlet velocity switched on over this time [s] (solver.ramps)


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
    gravity_ramp: float | None = None  # s over which gravity is switched on smoothly
    surface_tension: bool = False
    #: pressure force between particles of different phases (solver.terms.interface):
    #: "hu_adams" (number-density form of Hu & Adams 2006), "density_weighted" (the
    #: blended p~_ab of Adami, Hu & Adams 2010) or "eq5a"
    interface_pressure: str = "hu_adams"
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
    permeable: tuple[PermeablePatch, ...] = field(default_factory=tuple)
    probes: tuple[tuple[float, ...], ...] = field(default_factory=tuple)  # points [m]
    probe_every: int = 1  # steps between probe samples
