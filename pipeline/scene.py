"""Scene files: one schema (pydantic), SI units, validated before any work starts.

Every key has a description, a unit, a default (the paper's where it gives one)
and a range; unknown keys are refused. ``extends: other.yaml`` merges a base scene
(paths relative to the file). Errors name the file, the key and what was expected.
"""

from __future__ import annotations

import copy
from functools import partial
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, ValidationError,
                      field_validator, model_validator)

from .geometry.schema import Geometry
from .units import to_si

CONFIG_DIR = Path(__file__).resolve().parent.parent / "config"


class SceneError(ValueError):
    """A scene that cannot be run; the message says where and how to fix it."""


def _q(dimension: str):
    return BeforeValidator(partial(to_si, dimension=dimension))


Length = Annotated[float, _q("length")]
Velocity = Annotated[float, _q("velocity")]
Density = Annotated[float, _q("density")]
Viscosity = Annotated[float, _q("viscosity")]
Pressure = Annotated[float, _q("pressure")]
SurfaceTension = Annotated[float, _q("surface_tension")]
Time = Annotated[float, _q("time")]
Acceleration = Annotated[float, _q("acceleration")]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


#: The paper's materials (section 5). mu_l: the paper prints "0.2 uPa s"; 0.2 Pa s
#: is what gives its Oh = 1.01 (eq 14 with the liquid duct height, 0.5 mm, as the
#: length: 0.2 / sqrt(1233 * 5e-4 * 0.0636) = 1.01), so that is used.
PHASE_PRESETS = {
    "paper_gas": dict(rho0=13.2, mu=18.61e-6, gamma=1.0, c=340.0, sigma=0.0),
    "paper_liquid": dict(rho0=1233.0, mu=0.2, gamma=7.0, c=340.0, sigma=0.0636),
}


class Phase(Strict):
    name: str = Field(description="phase name, referred to by inlets and initial conditions")
    rho0: Density = Field(gt=0, description="reference density of eq 7 [kg/m^3]")
    mu: Viscosity = Field(ge=0, description="dynamic viscosity [Pa s]")
    gamma: float = Field(ge=1.0, le=10.0, description="polytropic ratio of the Cole EOS, eq 7 (gas 1, liquid 7)")
    c: Velocity = Field(340.0, gt=0, description="artificial speed of sound of eq 7 [m/s]")
    p_back: Pressure = Field(0.0, description="background pressure of eq 7 [Pa]")
    sigma: SurfaceTension = Field(0.0, ge=0, description="surface tension against the other phases [N/m]")

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data):
        if isinstance(data, dict) and "preset" in data:
            data = dict(data)
            name = data.pop("preset")
            if name not in PHASE_PRESETS:
                raise ValueError(f"unknown preset {name!r}; known: {sorted(PHASE_PRESETS)}")
            data = {**PHASE_PRESETS[name], **data}
        return data


class Domain(Strict):
    lo: list[Length] = Field(description="lower corner of the domain box [m]")
    hi: list[Length] = Field(description="upper corner of the domain box [m]")
    periodic: list[bool] = Field(description="periodicity per axis")


class Shifting(Strict):
    """Particle shifting of Sun et al. (2017), delta+-SPH, eq. (23) there:
    dr_a = -C1 Ma R^2 sum_b [1 + A (W_ab / W(dx))^n] grad W_ab V_b."""

    enabled: bool = Field(False, description="switch particle shifting on")
    A: float = Field(0.2, ge=0, le=1, description="tensile-correction weight R of Sun 2017 (0.2)")
    n: int = Field(4, ge=1, le=8, description="tensile-correction exponent of Sun 2017 (4)")
    max_displacement: float = Field(0.1, gt=0, le=0.5, description="cap on |dr| per step [dx]")
    velocity_correction: bool = Field(True, description="Taylor-correct v by grad(v).dr after a shift")


class PhasePair(Strict):
    """Surface tension of one pair of phases (overrides max(sigma_a, sigma_b))."""

    phases: list[str] = Field(min_length=2, max_length=2, description="the two phase names")
    sigma: SurfaceTension = Field(ge=0, description="surface tension of the pair [N/m]")


class Physics(Strict):
    viscosity: bool = Field(True, description="Cleary viscous force, eq 5b with Szewc mean viscosity eq 6")
    viscosity_model: Literal["cleary", "morris"] = Field(
        "cleary", description="cleary: eq 5b (conserves angular momentum, the paper's); morris: "
        "Morris, Fox & Zhu 1997 (exact second kernel moment on a lattice at h = dx)")
    density: Literal["summation", "continuity"] = Field(
        "summation", description="summation (eq 3, the paper's) or continuity with the delta-SPH "
        "diffusive term (Molteni & Colagrossi 2009; with shifting this is delta+-SPH, Sun et al. 2017)")
    delta: float = Field(0.1, ge=0, le=1, description="delta-SPH diffusion coefficient (continuity only)")
    surface_tension: bool = Field(False, description="CSF surface tension, eq 5d (Adami, Hu & Adams 2010)")
    surface_tension_pairs: list[PhasePair] = Field(
        default_factory=list, description="per phase-pair surface tension [N/m]; a pair not "
        "listed has max(sigma_a, sigma_b) of its phases")
    interface_pressure: Literal["hu_adams", "density_weighted", "eq5a"] = Field(
        "hu_adams", description="pressure force between particles of different phases: hu_adams "
        "= -(p_a V_a^2 + p_b V_b^2) grad W of Hu & Adams 2006 (energy-consistent with the "
        "summation density eq 3), density_weighted = the blended p~_ab of Adami, Hu & Adams "
        "2010 (unstable with eq 3 under fast gas shear), eq5a = the paper's single-phase form "
        "everywhere")
    gravity: list[Acceleration] | None = Field(None, description="body acceleration vector [m/s^2], null = off")
    gravity_ramp: Time | None = Field(None, gt=0, description="switch gravity on smoothly over this time "
                                      "(Adami 2012 / PySPH hydrostatic tank) [s]; null: at once")
    shifting: Shifting = Field(default_factory=Shifting)


class TimeControl(Strict):
    t_end: Time = Field(gt=0, description="physical end time [s]")
    output_interval: Time = Field(gt=0, description="time between snapshots [s]")
    C1: float = Field(0.5, gt=0, le=1, description="convective (CFL) coefficient of eq 9")
    C2: float = Field(0.25, gt=0, le=1, description="viscous coefficient of eq 9")
    C3: float = Field(0.25, gt=0, le=1, description="surface-tension coefficient of eq 9")
    C4: float = Field(0.5, gt=0, le=1, description="acceleration coefficient of eq 9")
    dt_fixed: Time | None = Field(None, gt=0, description="fixed time step [s] instead of eq 9 (benchmarks)")
    dt_collapse: float = Field(1e-4, gt=0, lt=1,
                               description="stop when dt falls below this fraction of the initial dt")


class Output(Strict):
    fields: list[str] = Field(default_factory=list, description="extra per-particle fields to write (e.g. a)")
    checkpoint_every: int = Field(500, ge=1, description="steps between checkpoints")
    keep_checkpoints: int = Field(2, ge=1, description="checkpoints kept on disk")
    sort_every: int = Field(20, ge=1, description="steps between cell-order locality sorts")
    probes: list[list[Length]] = Field(default_factory=list, description="probe points [m]: velocity "
                                       "and pressure written to RUNDIR/probes.h5 (for `airblast spectra`)")
    probe_every: int = Field(1, ge=1, description="steps between probe samples")


class VelocityField(Strict):
    profile: Literal["zero", "taylor_green", "shear_wave", "oscillating_drop", "inlet"] = Field(
        "zero", description="analytic initial velocity: taylor_green (2D), shear_wave u_x = U sin(2 pi z / L), "
        "oscillating_drop (2D, Adami 2010 sec. 4.2: u = U x/r0 (1 - y^2/(r0 r)) e^(-r/r0), "
        "v = -U y/r0 (1 - x^2/(r0 r)) e^(-r/r0) about the domain centre), inlet (the first inlet "
        "patch's imposed velocity, continued along its axis: a duct flow starts developed, not "
        "from rest, which would take the viscous time gap^2 / nu to develop)")
    U: Velocity = Field(1.0, description="velocity scale [m/s]")
    r0: Length = Field(0.05, gt=0, description="decay length of the oscillating_drop profile [m]")
    pressure: bool = Field(True, description="start from the flow's exact pressure (taylor_green; "
                           "hydrostatic under gravity), through the particle densities and masses")


class WallSide(Strict):
    """Wall layers (thickness >= R = 3h) outside one face of the domain box."""

    side: Literal["x-", "x+", "y-", "y+", "z-", "z+"] = Field(description="face of the domain box")
    slip: bool = Field(False, description="zero tangential stress instead of no-slip")
    velocity: list[Velocity] | None = Field(None, description="wall velocity u_w [m/s] (moving wall)")


class InletVelocity(Strict):
    """Imposed inlet velocity (paper section 5)."""

    profile: Literal["uniform", "laminar", "turbulent"] = Field(
        "laminar", description="axial profile: laminar (parabolic/annular Poiseuille), turbulent "
        "(mean 1/7 power law, no fluctuations) or uniform")
    U: Velocity = Field(description="bulk (area-mean) axial velocity [m/s], > 0")
    swirl: float = Field(0.0, ge=-5, le=5, description="swirl number S_w of eq 12 (3D; < 0 counter-rotates)")
    boundary_layer: Length | None = Field(None, gt=0, description="swirl boundary-layer thickness "
                                          "(default: 10 % of the gap) [m]")
    ramp: Time | None = Field(None, gt=0, description="switch the inlet velocity on smoothly over "
                              "this time (solver.ramps; from fluid at rest) [s]; null: at once")


class Permeable(Strict):
    """An inlet or outlet: markers on an axis-aligned plane, buffers behind it."""

    name: str = Field(description="patch name (used in messages and mass balance)")
    type: Literal["inlet", "outlet"]
    # the plane: given here, or (scenes with a geometry block) taken from the patch of the
    # same name in the particle file of `airblast lattice` (pipeline.permeable.resolve_boundaries)
    axis: Literal["x", "y", "z"] | None = Field(None, description="the plane is axis = position")
    position: Length | None = Field(None, description="plane position [m]")
    normal: list[float] | None = Field(None, description="unit marker normal, pointing into the domain")
    region: "Box | None" = Field(None, description="box bounding the patch face (its extent along axis is ignored)")
    centre: list[Length] | None = Field(None, description="3D: a point on the axis of a circular or "
                                        "annular face (the patch normal is the axis) [m]")
    r_in: Length = Field(0.0, ge=0, description="3D: inner radius of an annular face (0: a disc) [m]")
    r_out: Length | None = Field(None, gt=0, description="3D: outer radius of a circular/annular face [m]")
    phase: str | None = Field(None, description="phase injected (inlet) / expected (default: first)")
    velocity: InletVelocity | None = Field(None, description="inlet only: imposed velocity")
    pressure: Pressure | None = Field(None, description="outlet only: imposed pressure [Pa]")
    damping_time: Time | None = Field(None, gt=0, description="time average of the non-reflecting "
                                      "references (default: 20 acoustic times of the buffer, 20 R / c) [s]")


class Pipe(Strict):
    """A circular pipe along an axis: fluid inside radius, wall layers (>= R) around it."""

    axis: Literal["x", "y", "z"] = "z"
    centre: list[Length] = Field(description="a point on the pipe axis [m]")
    radius: Length = Field(gt=0, description="outer radius of the fluid [m]")
    inner_radius: Length = Field(0.0, ge=0, description="radius of a central rod (an annulus, e.g. "
                                 "the swirl splitter); 0: none [m]")
    slip: bool = Field(False, description="slip instead of no-slip pipe wall")


class Box(Strict):
    lo: list[Length]
    hi: list[Length]


class _Region(Strict):
    phase: str = Field(description="phase of the lattice particles inside the region")
    velocity: list[Velocity] | None = Field(None, description="initial velocity of the region's "
                                            "fluid particles [m/s] (default: initial.velocity)")


class BoxRegion(_Region):
    shape: Literal["box"]
    lo: list[Length] = Field(description="lower corner [m]")
    hi: list[Length] = Field(description="upper corner [m]")


class CircleRegion(_Region):
    shape: Literal["circle"]
    centre: list[Length] = Field(description="centre [m]")
    radius: Length = Field(gt=0, description="radius (a sphere in 3D) [m]")


class BandRegion(_Region):
    shape: Literal["band"]
    axis: int = Field(ge=0, le=2, description="axis normal to the band")
    lo: Length = Field(description="lower bound along axis [m]")
    hi: Length = Field(description="upper bound along axis [m]")


class SineRegion(_Region):
    shape: Literal["sine"]
    axis: int = Field(ge=0, le=2, description="axis normal to the interface (e.g. 1 = y)")
    along: int = Field(0, ge=0, le=2, description="axis the interface undulates along")
    level: Length = Field(description="mean interface position along axis [m]")
    amplitude: Length = Field(description="interface amplitude A [m] (signed)")
    wavelength: Length = Field(gt=0, description="interface wavelength [m]")
    side: Literal["above", "below"] = Field(
        "above", description="the region is where x_axis > (above) or < (below) "
        "level + A sin(2 pi (x_along - lo_along) / wavelength)")


Region = Annotated[BoxRegion | CircleRegion | BandRegion | SineRegion, Field(discriminator="shape")]


class Initial(Strict):
    fill: Literal["box", "file"] = Field("box", description="box: cell-centred lattice filling the domain; file: particle file")
    path: str | None = Field(None, description="particle file (data layout) when fill = file")
    phase: str | None = Field(None, description="phase of the lattice particles (default: the first phase)")
    fluid_box: Box | None = Field(None, description="part of the domain filled with fluid (default: all)")
    walls: list[WallSide] = Field(default_factory=list, description="wall layers around the domain box")
    pipe: Pipe | None = Field(None, description="a circular pipe wall (its group follows the walls')")
    regions: list[Region] = Field(default_factory=list, description="regions of other phases, applied in "
                                  "order over the lattice (wall particles too): box, circle, band, sine")
    velocity: VelocityField = Field(default_factory=VelocityField)
    perturb: float = Field(0.0, ge=0, lt=0.5, description="random lattice perturbation [dx], seeded")
    seed: int = Field(0, description="seed of the perturbation")


class Post(Strict):
    """Parameters of the post-processing stages run by the Snakemake DAG (pipeline/post;
    the paper's section 3 and Figs 17-26)."""

    axis: str = Field("z:0,0", description="nozzle axis and its centre in the other two axes, e.g. z:0,0")
    r_bins: str = Field(description="LO:HI:N radial bins of the spray and breakup maps [m]")
    z_bins: str = Field(description="LO:HI:N axial bins of the spray and breakup maps [m]")
    momentum_z: list[Length] = Field(min_length=2, max_length=2,
                                     description="first and last slice of the momentum fluxes [m]")
    momentum_spacing: Length = Field(gt=0, description="slice spacing of the momentum fluxes [m] (paper: 1 mm)")
    ftle_t0: Time = Field(ge=0, description="start of the forward FTLE window [s]")
    ftle_window: Time = Field(gt=0, description="FTLE integration time [s]")
    ftle_offset: Length = Field(0.0, description="position of the FTLE plane along its normal (y) [m]")
    spectra_df: float = Field(gt=0, description="frequency spacing of the spectra by zero padding [Hz]")
    min_diameter: float = Field(2.0, gt=0, description="droplets below this diameter in dx are dismissed (paper: 2)")
    average_first: int = Field(0, ge=0, description="first step of the time averages")
    u_ref: Velocity | None = Field(None, gt=0, description="bulk velocity of u'/U [m/s]")


class Scene(Strict):
    name: str = Field(description="scene name (used for output names)")
    dim: Literal[2, 3] = Field(description="spatial dimension")
    kernel: Literal["quintic", "wendland_c2"] = Field(
        "quintic", description="smoothing kernel: the paper's quintic spline (eq 2, support 3h) or "
        "Wendland C2 (support 2h, free of the pairing instability)")
    dx: Length = Field(gt=0, description="initial particle spacing [m]")
    h_over_dx: float = Field(1.0, ge=0.5, le=3.0, description="smoothing length h / dx (paper: 1.0)")
    domain: Domain
    phases: list[Phase] = Field(min_length=1)
    physics: Physics = Field(default_factory=Physics)
    time: TimeControl
    output: Output = Field(default_factory=Output)
    initial: Initial = Field(default_factory=Initial)
    boundaries: list[Permeable] = Field(default_factory=list, description="inlets and outlets")
    geometry: Geometry | None = Field(None, description="nozzle CAD or user STL/STEP for the preprocessing stages")
    post: Post | None = Field(None, description="post-processing parameters of the Snakemake DAG")

    @field_validator("phases")
    @classmethod
    def _unique_phases(cls, v):
        names = [p.name for p in v]
        if len(set(names)) != len(names):
            raise ValueError(f"phase names must be unique, got {names}")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        d = self.dim
        for key in ("lo", "hi", "periodic"):
            if len(getattr(self.domain, key)) != d:
                raise ValueError(f"domain.{key} needs {d} entries for dim = {d}")
        for k in range(d):
            if self.domain.hi[k] <= self.domain.lo[k]:
                raise ValueError(f"domain.hi[{k}] must exceed domain.lo[{k}]")
        for i, pt in enumerate(self.output.probes):
            if len(pt) != d:
                raise ValueError(f"output.probes[{i}] needs {d} coordinates for dim = {d}")
        if self.physics.gravity is not None and len(self.physics.gravity) != d:
            raise ValueError(f"physics.gravity needs {d} entries for dim = {d}")
        for w in self.initial.walls:
            axis = "xyz".index(w.side[0])
            if axis >= d:
                raise ValueError(f"initial.walls: side {w.side!r} does not exist in {d}D")
            if self.domain.periodic[axis]:
                raise ValueError(f"initial.walls: side {w.side!r} is on periodic axis {axis}; "
                                 "set domain.periodic false there")
            if w.velocity is not None and len(w.velocity) != d:
                raise ValueError(f"initial.walls {w.side}: velocity needs {d} entries")
        for b in self.boundaries:
            where = f"boundaries patch {b.name!r}"
            missing = [f for f in ("axis", "position", "normal", "region") if getattr(b, f) is None]
            if missing and self.geometry is None:
                raise ValueError(f"{where}: give {', '.join(missing)} (or a geometry block, whose "
                                 "patch of this name then defines the plane)")
            if missing:
                continue  # placed from the particle file (pipeline.permeable.resolve_boundaries)
            k = "xyz".index(b.axis)
            if k >= d or len(b.normal) != d:
                raise ValueError(f"{where}: axis/normal do not fit dim = {d}")
            if abs(abs(b.normal[k]) - 1.0) > 1e-12 or any(abs(b.normal[j]) > 1e-12 for j in range(d) if j != k):
                raise ValueError(f"{where}: normal {b.normal} must be the unit vector +-e_{b.axis} "
                                 "(planes are axis-aligned)")
            sign = 1 if b.normal[k] > 0 else -1
            probe = b.position + sign * 1e-9 * (self.domain.hi[k] - self.domain.lo[k])
            if not (self.domain.lo[k] <= probe <= self.domain.hi[k]):
                raise ValueError(f"{where}: the marker normal {b.normal} points out of the domain "
                                 f"(plane {b.axis} = {b.position:g}); it must point into it")
            if b.type == "outlet" and b.pressure is None:
                raise ValueError(f"{where}: an outlet needs 'pressure' (the imposed pressure, Pa)")
            if b.type == "outlet" and b.velocity is not None:
                raise ValueError(f"{where}: an outlet takes no 'velocity' (it is recorded)")
            if b.type == "inlet":
                if b.velocity is None:
                    raise ValueError(f"{where}: an inlet needs 'velocity'")
                if b.velocity.U <= 0:
                    raise ValueError(f"{where}: the inlet profile has a negative or zero flow rate "
                                     f"(U = {b.velocity.U:g} m/s); U is the bulk velocity along the normal")
                if d == 3 and b.r_out is None:
                    raise ValueError(f"{where}: a 3D inlet needs r_out (and centre) for its profile")
            if self.domain.periodic[k]:
                raise ValueError(f"{where}: axis {b.axis} is periodic; a permeable patch needs a "
                                 "non-periodic axis")
            if b.phase is not None and b.phase not in [p.name for p in self.phases]:
                raise ValueError(f"{where}: phase {b.phase!r} is not one of the phases")
        if self.initial.fill == "file" and not self.initial.path:
            raise ValueError("initial.path is required when initial.fill = file")
        names = [p.name for p in self.phases]
        if self.initial.phase is not None and self.initial.phase not in names:
            raise ValueError(f"initial.phase {self.initial.phase!r} is not one of the phases {names}")
        if self.physics.surface_tension and not (any(p.sigma > 0 for p in self.phases) or
                                                 any(q.sigma > 0 for q in self.physics.surface_tension_pairs)):
            raise ValueError("physics.surface_tension is on but no phase has sigma > 0")
        for q in self.physics.surface_tension_pairs:
            for nm in q.phases:
                if nm not in names:
                    raise ValueError(f"physics.surface_tension_pairs: phase {nm!r} is not one of {names}")
            if q.phases[0] == q.phases[1]:
                raise ValueError(f"physics.surface_tension_pairs: a pair needs two different phases, got {q.phases}")
        for i, r in enumerate(self.initial.regions):
            key = f"initial.regions[{i}]"
            if r.phase not in names:
                raise ValueError(f"{key}.phase: {r.phase!r} is not one of the phases {names}")
            for f in ("lo", "hi", "centre", "velocity"):
                if isinstance(getattr(r, f, None), list) and len(getattr(r, f)) != d:
                    raise ValueError(f"{key}.{f} needs {d} entries for dim = {d}")
            for f in ("axis", "along"):
                if getattr(r, f, 0) >= d:
                    raise ValueError(f"{key}.{f}: axis {getattr(r, f)} does not exist in {d}D")
        if self.post is not None and self.post.ftle_t0 + self.post.ftle_window > self.time.t_end * (1 + 1e-9):
            raise ValueError(f"post.ftle_t0 + post.ftle_window ({self.post.ftle_t0 + self.post.ftle_window:g} s) "
                             f"exceeds time.t_end ({self.time.t_end:g} s)")
        if self.time.output_interval > self.time.t_end:
            raise ValueError("time.output_interval exceeds time.t_end")
        return self

    @property
    def h(self) -> float:
        return self.h_over_dx * self.dx

    def phase_index(self, name: str | None) -> int:
        return 0 if name is None else [p.name for p in self.phases].index(name)

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.model_dump(mode="json"), sort_keys=False)


def _deep_merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = v
    return out


def _read_raw(path: Path, seen: tuple = ()) -> dict:
    if path in seen:
        raise SceneError(f"{path}: 'extends' forms a cycle")
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise SceneError(f"scene file {path} does not exist") from None
    except yaml.YAMLError as e:
        raise SceneError(f"{path}: not valid YAML: {e}") from None
    if not isinstance(raw, dict):
        raise SceneError(f"{path}: a scene must be a mapping of keys, got {type(raw).__name__}")
    base = raw.pop("extends", None)
    if base is not None:
        raw = _deep_merge(_read_raw((path.parent / base).resolve(), seen + (path,)), raw)
    return raw


def _describe(err: dict) -> str:
    loc = ".".join(str(p) if not isinstance(p, int) else f"[{p}]" for p in err["loc"]).replace(".[", "[")
    typ, msg = err["type"], err["msg"]
    if typ == "extra_forbidden":
        return f"key '{loc}': unknown key (remove it or check its spelling)"
    if typ == "missing":
        return f"key '{loc}': required key is missing"
    got = err.get("input")
    got = "" if isinstance(got, dict) else f" (got {got!r})"
    return f"key '{loc}': {msg.removeprefix('Value error, ')}{got}"


def parse_scene(data: dict, source: str = "<scene>", overrides: dict | None = None) -> Scene:
    if overrides:
        data = _deep_merge(data, overrides)
    try:
        return Scene.model_validate(data)
    except ValidationError as e:
        lines = [_describe(err) for err in e.errors()]
        raise SceneError(f"{source}: invalid scene\n  " + "\n  ".join(lines)) from None


def load_scene(path: str | Path, overrides: dict | None = None) -> Scene:
    """Read, merge ``extends``, apply ``overrides`` and validate a scene file."""
    path = Path(path).resolve()
    return parse_scene(_read_raw(path), str(path), overrides)
