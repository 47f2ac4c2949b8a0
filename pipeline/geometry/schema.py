"""Scene block ``geometry:``: the parametric airblast nozzle of Chaussonnet et al.
(2020, section 4, Table 1, Figs 5-6) or a user STL/STEP with declared units and
patch definitions.

Coordinates: the nozzle axis is z, the nozzle inlet plane is z = -nozzle_length,
the nozzle exit plane z = 0 and the cavity spans 0 <= z <= cavity_length.
Radii are the *dashed-line* radii of Fig 6 (fluid boundaries); every wall between
two ducts is ``wall_thickness`` thick radially (Fig 6: "the radius to the plain
lines are 0.1 mm larger than the neighbouring dashed line").

Values marked **[paper]** are Table 1 / section 4 of the paper; values marked
**[chosen]** are not given by the paper and were chosen here as plausible
(they are scene keys, so a user can change them).

References
----------
Chaussonnet, G. et al. (2020), Progress in the SPH method to simulate and
post-process numerical simulations of annular airblast atomizers, Flow Turbul.
Combust. 105, sections 3-5, Table 1, Figs 5-6.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from ..units import to_si

Length = Annotated[float, BeforeValidator(lambda v: to_si(v, "length"))]

#: patch roles: walls get a wall shell, permeable patches get markers + buffers
PatchRole = Literal["wall_noslip", "wall_slip", "inlet", "outlet"]
PERMEABLE = ("inlet", "outlet")

#: the patches of the parametric nozzle, in group-id order (group = index + 1)
NOZZLE_PATCHES: dict[str, str] = {
    "inlet_stage1": "inlet", "inlet_liquid": "inlet", "inlet_stage2": "inlet",
    "inlet_entrainment": "inlet", "outlet": "outlet",
    "wall_nozzle": "wall_noslip", "wall_cavity": "wall_slip",
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Nozzle(_Strict):
    """The generic annular airblast atomizer (section 4, Table 1, Fig 6)."""

    stage1_r_in: Length = Field(0.5e-3, gt=0, description="[paper] stage 1 inlet inner radius = swirl-splitter radius [m]")
    stage1_r_out: Length = Field(2.5e-3, gt=0, description="[paper] stage 1 inlet outer radius [m]")
    stage1_exit_r_out: Length = Field(1.0e-3, gt=0, description="[paper] stage 1 exit outer radius [m]")
    liquid_r_in: Length = Field(2.6e-3, gt=0, description="[paper] liquid duct inlet inner radius [m]")
    liquid_r_out: Length = Field(3.1e-3, gt=0, description="[paper] liquid duct inlet outer radius [m]")
    liquid_exit_r_in: Length = Field(1.1e-3, gt=0, description="[paper] liquid duct exit inner radius [m]")
    liquid_exit_r_out: Length = Field(1.6e-3, gt=0, description="[paper] liquid duct exit outer radius [m]")
    stage2_r_in: Length = Field(3.2e-3, gt=0, description="[paper] stage 2 inlet inner radius [m]")
    stage2_r_out: Length = Field(3.7e-3, gt=0, description="[paper] stage 2 inlet outer radius [m]")
    stage2_exit_r_in: Length = Field(1.7e-3, gt=0, description="[paper] stage 2 exit inner radius [m]")
    stage2_exit_r_out: Length = Field(2.2e-3, gt=0, description="[paper] stage 2 exit outer radius (lip) [m]")
    entrainment_r_in: Length = Field(3.8e-3, gt=0, description="[paper] entrainment annulus inner radius at the inlet [m]")
    wall_thickness: Length = Field(0.1e-3, gt=0, description="[paper, Fig 6] radial thickness of the nozzle walls [m]")
    cavity_length: Length = Field(15e-3, gt=0, description="[paper] cavity length [m]")
    cavity_diameter: Length = Field(12.4e-3, gt=0, description="[paper] cavity diameter (= 2 x entrainment R_out 6.2 mm) [m]")
    inlet_length: Length = Field(2.0e-3, gt=0, description="[chosen] straight duct length after the inlet plane [m]")
    converge_length: Length = Field(3.0e-3, gt=0, description="[chosen] length of the converging section (cosine profile, tangent at both ends) [m]")
    exit_length: Length = Field(1.0e-3, gt=0, description="[chosen] length of the exit section (straight for stage 1 / liquid, curved lip for stage 2) [m]")
    lip_radius: Length = Field(2.0e-3, gt=0, description="[chosen] radius of curvature of the stage-2 outer lip over the exit section; "
                               "the lip leaves at asin(exit_length / lip_radius) = 30 deg towards the axis [m]")
    splitter_length: Length = Field(2.0e-3, gt=0, description="[chosen] length of the swirl splitter (rod of radius stage1_r_in "
                                    "from the inlet plane, blunt end; Table 1 gives no splitter at the exit) [m]")

    liquid_extension: Length = Field(0.0, ge=0, description="[chosen] the liquid region (initial liquid) continues "
                                     "this far beyond the liquid-duct exit into the cavity, as an annular sheet "
                                     "of the exit radii: an initial condition that saves the time the liquid "
                                     "needs to reach the lip; 0: the duct only [m]")

    @property
    def nozzle_length(self) -> float:
        return self.inlet_length + self.converge_length + self.exit_length

    @model_validator(mode="after")
    def _check(self):
        t = self.wall_thickness
        inlet = [self.stage1_r_in, self.stage1_r_out, self.liquid_r_in, self.liquid_r_out,
                 self.stage2_r_in, self.stage2_r_out, self.entrainment_r_in, self.cavity_diameter / 2]
        if any(b <= a for a, b in zip(inlet, inlet[1:])):
            raise ValueError(f"inlet radii must increase from the axis outwards, got {inlet}")
        exit_ = [self.stage1_exit_r_out, self.liquid_exit_r_in, self.liquid_exit_r_out,
                 self.stage2_exit_r_in, self.stage2_exit_r_out]
        if any(b <= a for a, b in zip(exit_, exit_[1:])):
            raise ValueError(f"exit radii must increase from the axis outwards, got {exit_}")
        for a, b, what in ((self.stage1_r_out, self.liquid_r_in, "stage 1 / liquid"),
                           (self.liquid_r_out, self.stage2_r_in, "liquid / stage 2"),
                           (self.stage2_r_out, self.entrainment_r_in, "stage 2 / entrainment"),
                           (self.stage1_exit_r_out, self.liquid_exit_r_in, "stage 1 / liquid (exit)"),
                           (self.liquid_exit_r_out, self.stage2_exit_r_in, "liquid / stage 2 (exit)")):
            if abs((b - a) - t) > 1e-9:
                raise ValueError(f"the {what} wall is {(b - a) * 1e3:.4g} mm thick, expected wall_thickness "
                                 f"{t * 1e3:.4g} mm (radial, Fig 6)")
        if self.exit_length >= self.lip_radius:
            raise ValueError("exit_length must be shorter than lip_radius (the lip is a circular arc)")
        if self.splitter_length > self.nozzle_length:
            raise ValueError("splitter_length exceeds the nozzle length")
        if self.liquid_extension >= self.cavity_length:
            raise ValueError("liquid_extension must be shorter than the cavity")
        if self.stage2_exit_r_out + t >= self.cavity_diameter / 2:
            raise ValueError("the nozzle does not fit into the cavity")
        return self


class Plane(_Strict):
    point: list[Length] = Field(min_length=3, max_length=3, description="a point of the plane [m]")
    normal: list[float] = Field(min_length=3, max_length=3, description="plane normal (any length)")
    tolerance: Length = Field(1e-6, gt=0, description="faces whose vertices are this close to the plane belong to it [m]")


class BoxRegion(_Strict):
    lo: list[Length] = Field(min_length=3, max_length=3, description="lower corner [m]")
    hi: list[Length] = Field(min_length=3, max_length=3, description="upper corner [m]")


class PatchDef(_Strict):
    """A named boundary patch of a user geometry: faces on a plane, faces whose
    centroid lies in a box, or the faces of a separate STL file (same units)."""

    name: str = Field(description="patch name (e.g. inlet_liquid, wall_nozzle)")
    role: PatchRole = Field(description="wall_noslip / wall_slip (thickened) or inlet / outlet (permeable)")
    plane: Plane | None = Field(None, description="faces lying on this plane")
    box: BoxRegion | None = Field(None, description="faces whose centroid is in this box")
    file: str | None = Field(None, description="STL holding this patch's faces (matched by centroid)")

    @model_validator(mode="after")
    def _one(self):
        if sum(x is not None for x in (self.plane, self.box, self.file)) > 1:
            raise ValueError(f"patch {self.name!r}: give at most one of plane, box, file")
        return self


class PhaseRegion(_Strict):
    phase: str = Field(description="phase name (one of the scene's phases)")
    box: BoxRegion | None = Field(None, description="particles in this box get the phase")
    file: str | None = Field(None, description="closed STL; particles inside get the phase")


class UserGeometry(_Strict):
    """A user's fluid volume as STL or STEP."""

    path: str = Field(description="STL or STEP file of the closed fluid volume (relative to the scene file)")
    unit: Literal["m", "mm", "um", "cm", "in"] = Field(description="length unit of the file's coordinates")
    patches: list[PatchDef] = Field(min_length=1, description="patch definitions, first match wins; faces "
                                    "matching none go to the last patch with an empty selector (the default)")
    phase_regions: list[PhaseRegion] = Field(default_factory=list, description="phase per region, first match wins")
    default_phase: str | None = Field(None, description="phase outside every region (default: the first phase)")


class Geometry(_Strict):
    """Geometry of the scene: parametric nozzle (default) or a user file."""

    source: Literal["nozzle", "file"] = Field("nozzle", description="nozzle: parametric atomizer; file: user STL/STEP")
    nozzle: Nozzle = Field(default_factory=Nozzle)
    file: UserGeometry | None = Field(None, description="user geometry when source = file")
    gas_phase: str | None = Field(None, description="phase of the gas regions (default: the first phase)")
    liquid_phase: str | None = Field(None, description="phase of the liquid duct (default: the second phase, if any)")
    mesh_size: Length = Field(1.0e-3, gt=0, description="[chosen] largest STL edge [m]")
    mesh_curvature: int = Field(20, ge=8, le=400, description="[chosen] STL edges per 2 pi of surface curvature")
    pack_iterations: int = Field(300, ge=0, le=100000, description="[chosen] most packing iterations of "
                                 "`airblast pack` (it stops earlier when converged); 0: no packing")
    settle_steps: int = Field(0, ge=0, le=100000, description="[chosen] damped steps of `airblast settle` under "
                              "the solver's own equations, inlets at rest (0: the packed start as it is)")
    settle_factor: float = Field(0.98, gt=0.0, lt=1.0, description="fraction of the fluid's velocity kept after "
                                 "each settling step (Colagrossi 2012's damping, beta = (1 - f) / dt)")
    wall_layers: float = Field(3.0, ge=1.0, le=6.0, description="wall shell thickness R in h (paper: R = 3h, the kernel support)")

    @model_validator(mode="after")
    def _check(self):
        if self.source == "file" and self.file is None:
            raise ValueError("geometry.file is required when geometry.source = file")
        return self
