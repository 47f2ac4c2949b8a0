"""Non-dimensional numbers of an airblast atomizer (paper section 5, eqs 13-16, Table 3).

Hydraulic diameters as the paper defines them: D_h = 2 (R_out - R_in) of an annular
duct (eq 13); a duct without inner wall (R_in = '-' in Table 1, the stage-1 exit) is
a disc and D_h = 2 R_out. Sections are the nozzle *exit* sections (Table 1), as the
paper uses for M_F. Gas total velocity U_g,tot = sqrt(U_z^2 + U_theta^2) with
U_theta = S_w U_z (eq 12, S_w ~ u_theta(R_out) / U_z).

    Re = rho U D_h / mu,  We_l = rho_l U_l^2 D_h,l / sigma,  We_g = rho_g U_g,tot^2 D_h,g / sigma   (13)
    M_phi = rho_g U_z U_g,tot / (rho_l U_l^2)
    Oh = mu_l / sqrt(rho_l D_h,l sigma)                                                          (14)
    GLR = rho_g (U_z,1 A_1 + U_z,2 A_2) / (rho_l U_l A_l)                                        (15)
    M_F = rho_g (U_z,1 U_g,tot,1 A_1 + U_z,2 U_g,tot,2 A_2) / (rho_l U_l^2 A_l)                 (16)

Source of the constants: Chaussonnet et al. 2020, Table 1 (radii, mm), Table 2 (bulk
velocities, swirl numbers), section 5 (materials) and Table 3 (the paper's values).
The paper prints mu_l = "0.2 uPa s"; 0.2 Pa s is taken (a viscous slurry; it gives
Oh = 1.01 with the duct height 0.5 mm, see the flags).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

#: Table 1 (mm -> m): exit radii (R_in None = no inner wall).
PAPER_NOZZLE_EXIT = {"stage1": (None, 1.0e-3), "liquid": (1.1e-3, 1.6e-3), "stage2": (1.7e-3, 2.2e-3)}
PAPER_NOZZLE_INLET = {"stage1": (0.5e-3, 2.5e-3), "liquid": (2.6e-3, 3.1e-3), "stage2": (3.2e-3, 3.7e-3),
                      "entrainment": (3.8e-3, 6.2e-3)}
#: Section 5 materials.
PAPER_GAS = dict(rho=13.2, mu=18.61e-6)
PAPER_LIQUID = dict(rho=1233.0, mu=0.2, sigma=0.0636)
#: Table 2: bulk velocities [m/s] and swirl numbers.
PAPER_CASES = {
    "paper_L1": dict(U_z1=50.0, U_z2=50.0, U_ent=20.0, U_l=1.0, S_w1=1.0, S_w2=-1.0),
    "paper_L2": dict(U_z1=100.0, U_z2=100.0, U_ent=40.0, U_l=2.0, S_w1=1.0, S_w2=-1.0),
}
#: Table 3 (and Table 2's Re_g, section 5's Oh) as printed.
PAPER_TABLE3 = {
    "paper_L1": dict(Re_l=1960, We_l=19, We_g=1038, M_phi=38, GLR=1.17, M_F=83, Oh=1.01, Re_g=36.67e3),
    "paper_L2": dict(Re_l=3920, We_l=78, We_g=4151, M_phi=38, GLR=1.17, M_F=83, Oh=1.01, Re_g=73.33e3),
}


def hydraulic_diameter(r_in: float | None, r_out: float) -> float:
    """D_h = 2 (R_out - R_in) (eq 13); a disc (no R_in) gives 2 R_out."""
    return 2.0 * (r_out - (r_in or 0.0))


def annulus_area(r_in: float | None, r_out: float) -> float:
    return math.pi * (r_out**2 - (r_in or 0.0) ** 2)


@dataclass(frozen=True)
class Stage:
    """A gas stage: exit radii [m], bulk axial velocity [m/s], swirl number."""

    r_in: float | None
    r_out: float
    U_z: float
    S_w: float


def nondim_numbers(*, stages: dict[str, Stage], liquid_r: tuple, U_l: float, rho_g: float,
                   mu_g: float, rho_l: float, mu_l: float, sigma: float) -> dict:
    """Eqs 13-16 from plain numbers. ``stages``: name -> Stage (two for GLR/M_F, eqs 15-16);
    ``liquid_r`` = (R_in, R_out) of the liquid duct. Per-stage numbers are dicts."""
    D_l = hydraulic_diameter(*liquid_r)
    A_l = annulus_area(*liquid_r)
    out = {"D_h_l": D_l, "A_l": A_l}
    We_g, Re_g, M_phi, D_g, U_tot = {}, {}, {}, {}, {}
    num_glr = num_mf = 0.0
    for name, s in stages.items():
        u_tot = abs(s.U_z) * math.sqrt(1.0 + s.S_w**2)
        D = hydraulic_diameter(s.r_in, s.r_out)
        A = annulus_area(s.r_in, s.r_out)
        D_g[name], U_tot[name] = D, u_tot
        We_g[name] = rho_g * u_tot**2 * D / sigma
        Re_g[name] = rho_g * abs(s.U_z) * D / mu_g
        M_phi[name] = rho_g * abs(s.U_z) * u_tot / (rho_l * U_l**2)
        num_glr += s.U_z * A
        num_mf += abs(s.U_z) * u_tot * A
    out.update(D_h_g=D_g, U_g_tot=U_tot, We_g=We_g, Re_g=Re_g, M_phi=M_phi)
    out["We_l"] = rho_l * U_l**2 * D_l / sigma
    out["Re_l"] = rho_l * U_l * D_l / mu_l
    out["Oh"] = mu_l / math.sqrt(rho_l * D_l * sigma)
    out["GLR"] = rho_g * num_glr / (rho_l * U_l * A_l)
    out["M_F"] = rho_g * num_mf / (rho_l * U_l**2 * A_l)
    return out


def paper_case(name: str) -> dict:
    """Keyword arguments of ``nondim_numbers`` for ``paper_L1`` / ``paper_L2``."""
    if name not in PAPER_CASES:
        raise ValueError(f"unknown case {name!r}; known: {sorted(PAPER_CASES)}")
    c = PAPER_CASES[name]
    ex = PAPER_NOZZLE_EXIT
    return dict(stages={"stage1": Stage(*ex["stage1"], c["U_z1"], c["S_w1"]),
                        "stage2": Stage(*ex["stage2"], c["U_z2"], c["S_w2"])},
                liquid_r=ex["liquid"], U_l=c["U_l"], rho_g=PAPER_GAS["rho"], mu_g=PAPER_GAS["mu"],
                rho_l=PAPER_LIQUID["rho"], mu_l=PAPER_LIQUID["mu"], sigma=PAPER_LIQUID["sigma"])


def compare_with_paper(name: str, numbers: dict, rtol: float = 0.03) -> dict:
    """Table 3 beside our numbers; flag every column that does not follow from Tables 1-2."""
    paper = PAPER_TABLE3[name]
    mu_l, rho_l, sig = PAPER_LIQUID["mu"], PAPER_LIQUID["rho"], PAPER_LIQUID["sigma"]
    ours = {"Re_l": numbers["Re_l"], "We_l": numbers["We_l"], "We_g": numbers["We_g"]["stage2"],
            "M_phi": numbers["M_phi"]["stage2"], "GLR": numbers["GLR"], "M_F": numbers["M_F"],
            "Oh": numbers["Oh"], "Re_g": numbers["Re_g"]["stage2"]}
    reasons = {
        "Re_l": (f"rho_l U_l D_h,l / mu_l = {ours['Re_l']:.4g} with mu_l = {mu_l} Pa s; the paper's value "
                 f"would need mu_l = {rho_l * PAPER_CASES[name]['U_l'] * numbers['D_h_l'] / paper['Re_l']:.3g} Pa s "
                 "(neither 0.2 Pa s nor the printed 0.2 uPa s), so it does not follow from Tables 1-2"),
        "Oh": (f"eq 14 with D_h,l = 2 (R_out - R_in) = {numbers['D_h_l'] * 1e3:.2g} mm gives {ours['Oh']:.3g}; "
               f"the paper's 1.01 is obtained with the duct height R_out - R_in = 0.5 mm "
               f"({mu_l / math.sqrt(rho_l * 0.5e-3 * sig):.3g}), as the text says ('based on the height')"),
        "Re_g": (f"rho_g U_z D_h,g / mu_g = {ours['Re_g']:.5g} with mu_g = {PAPER_GAS['mu']} Pa s and "
                 "D_h,g = 1 mm; Table 2's value follows with mu_g = 18.0 uPa s instead of 18.61"),
    }
    cols = {}
    for k, pv in paper.items():
        rel = abs(ours[k] - pv) / abs(pv)
        ok = rel <= rtol
        cols[k] = dict(ours=ours[k], paper=pv, rel_diff=rel, follows=ok)
        if not ok:
            cols[k]["reason"] = reasons.get(k, "differs beyond rounding of the printed value")
    return cols


def _phase_props(raw_phases, name):
    from pipeline.scene import Phase
    for p in raw_phases:
        ph = Phase.model_validate(p)
        if ph.name == name:
            return ph
    raise ValueError(f"phase {name!r} not in the scene's phases")


def from_scene_file(path) -> tuple[dict, str | None]:
    """Keyword arguments of ``nondim_numbers`` from a scene YAML with an optional
    ``nozzle:`` block (read here, not by the scene schema)::

        nozzle:
          gas_phase: gas
          liquid_phase: liquid
          liquid: {r_in: 1.1e-3, r_out: 1.6e-3, U: 1.0}
          stages:
            stage1: {r_in: null, r_out: 1.0e-3, U_z: 50.0, S_w: 1.0}
            stage2: {r_in: 1.7e-3, r_out: 2.2e-3, U_z: 50.0, S_w: -1.0}

    or ``nozzle: {case: paper_L1}``. Returns (kwargs, paper case name or None)."""
    raw = yaml.safe_load(Path(path).read_text()) or {}
    if "nozzle" not in raw:
        return from_geometry_scene(path)
    noz = raw.get("nozzle")
    if noz is None:
        raise ValueError(f"{path}: no 'nozzle' block (give one, or use paper_L1 / paper_L2)")
    if "case" in noz:
        return paper_case(noz["case"]), noz["case"]
    gas = _phase_props(raw.get("phases", []), noz["gas_phase"])
    liq = _phase_props(raw.get("phases", []), noz["liquid_phase"])
    stages = {k: Stage(v.get("r_in"), float(v["r_out"]), float(v["U_z"]), float(v.get("S_w", 0.0)))
              for k, v in noz["stages"].items()}
    L = noz["liquid"]
    return dict(stages=stages, liquid_r=(L.get("r_in"), float(L["r_out"])), U_l=float(L["U"]),
                rho_g=gas.rho0, mu_g=gas.mu, rho_l=liq.rho0, mu_l=liq.mu, sigma=liq.sigma), None


def duct_radii(nz) -> tuple[dict, dict]:
    """(inlet, exit) radii (r_in, r_out) of stage 1, the liquid duct and stage 2 of a
    parametric nozzle (pipeline.geometry.schema.Nozzle); r_in None: a disc."""
    exit_r = {"stage1": (None, nz.stage1_exit_r_out), "stage2": (nz.stage2_exit_r_in, nz.stage2_exit_r_out),
              "liquid": (nz.liquid_exit_r_in, nz.liquid_exit_r_out)}
    inlet_r = {"stage1": (nz.stage1_r_in, nz.stage1_r_out), "stage2": (nz.stage2_r_in, nz.stage2_r_out),
               "liquid": (nz.liquid_r_in, nz.liquid_r_out)}
    return inlet_r, exit_r


def contraction(nz) -> dict[str, float]:
    """A_inlet / A_exit of each duct: U_exit = U_inlet x this (mass balance)."""
    inlet_r, exit_r = duct_radii(nz)
    return {k: annulus_area(*inlet_r[k]) / annulus_area(*exit_r[k]) for k in exit_r}


def from_geometry_scene(path) -> tuple[dict, str | None]:
    """``nondim_numbers`` keywords of a pipeline scene (parametric nozzle + inlets): the
    exit sections of the nozzle, exit bulk velocities from the inlets' by mass balance
    (U_exit = U_inlet A_inlet / A_exit), swirl numbers of the inlets. A scene named
    paper_L1 / paper_L2 is compared with Table 3."""
    from pipeline.scene import load_scene
    sc = load_scene(path)
    nz, g = sc.geometry.nozzle, sc.geometry
    inlet = {b.name: b for b in sc.boundaries if b.type == "inlet"}
    for name in ("inlet_stage1", "inlet_stage2", "inlet_liquid"):
        if name not in inlet:
            raise ValueError(f"{path}: boundaries needs an entry {name!r} for the non-dimensional numbers")
    _, exit_r = duct_radii(nz)
    U = {k: inlet[f"inlet_{k}"].velocity.U * f for k, f in contraction(nz).items()}
    stages = {k: Stage(exit_r[k][0], exit_r[k][1], U[k], inlet[f"inlet_{k}"].velocity.swirl)
              for k in ("stage1", "stage2")}
    gas = sc.phases[sc.phase_index(g.gas_phase)]
    liq = sc.phases[sc.phase_index(g.liquid_phase) if g.liquid_phase else 1]
    return dict(stages=stages, liquid_r=exit_r["liquid"], U_l=U["liquid"], rho_g=gas.rho0, mu_g=gas.mu,
                rho_l=liq.rho0, mu_l=liq.mu, sigma=liq.sigma), (sc.name if sc.name in PAPER_CASES else None)


def write_nondim(scene: str, out) -> dict:
    """``airblast nondim SCENE|paper_L1|paper_L2 --out FILE.json``."""
    from solver.io import write_json_atomic
    if scene in PAPER_CASES:
        kw, case = paper_case(scene), scene
    else:
        kw, case = from_scene_file(scene)
    res = nondim_numbers(**kw)
    if case is not None:
        res["paper"] = compare_with_paper(case, res)
        res["case"] = case
    res["inputs"] = {k: ({n: vars(s) for n, s in v.items()} if k == "stages" else v) for k, v in kw.items()}
    write_json_atomic(out, res)
    return res
