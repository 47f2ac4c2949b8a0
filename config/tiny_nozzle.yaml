# The tiny nozzle: the paper's annular airblast atomizer (Chaussonnet et al. 2020,
# section 4, Fig 6) coarsened and shortened so that `snakemake --cores 2` runs the
# whole DAG in minutes, with the paper's materials (presets) and a case like L2
# (Table 2: U_z,1 = U_z,2 = 100 m/s, S_w,1 = 1, S_w,2 = -1, U_ent = 40 m/s, U_l = 2 m/s).
#
# What was scaled, and why (the paper's values in brackets):
# - dx = 0.1 mm [33.33 um]: 3x coarser, 27x fewer particles per volume.
# - walls 0.2 mm = 2 dx thick [0.1 mm = 3 dx], so each radius of Table 1 is redrawn in
#   units of dx: ducts 4-5 dx wide at the exit (liquid sheet 4 dx). A wall thinner than
#   the support R = 3 dx has fluid on both faces within reach of its particles; each wall
#   particle's Adami state sums only the fluid on its own face (solver/terms/walls.py).
#   The radial layout (splitter, stage 1, liquid, stage 2 with its lip curved to the axis,
#   entrainment) and the inlet-to-exit area contraction (about 2) are kept.
# - ducts 1.2 mm long [chosen ~6 mm], cavity 1.2 mm long and 5.4 mm in diameter
#   [15 mm, 12.4 mm]: the cavity holds a few liquid-sheet breakup times
#   t* = (h_l / U_g) sqrt(rho_l / rho_g) ~ 4e-6 s of gas transit at 100 m/s.
# - liquid speed of sound c = 100 m/s [340]: the packed liquid's number density has a
#   noise of about 1.5 % at this dx, which through rho_l c^2 = 1.4e8 Pa (c = 340) is
#   +-20 bar of pressure noise on a 3 bar background: 12-45 % of the liquid particles then
#   carried a negative pressure, the tensile instability pulled liquid into the 2-dx walls
#   and the run diverged at 64 us. With c = 100 (rho_l c^2 = 1.2e7 Pa) the noise is about
#   +-2 bar and every liquid pressure stays positive (measured). c = 100 m/s still meets
#   the weakly-compressible rule c >= 10 max(U_l, sqrt(dp / rho_l)) (U_l < 3 m/s, and the
#   gas's dynamic pressure 1.3e5 Pa gives sqrt(dp / rho_l) = 10 m/s); the time step,
#   set by the gas's c = 340 m/s, is unchanged.
# - the liquid duct starts full of liquid, and the sheet is initialised 0.4 mm beyond
#   the lip (geometry.liquid_extension), since at 2 m/s the liquid would need 0.2 ms
#   to leave the lip by itself.
# - inlet velocities are ramped over 10 us (boundaries[*].velocity.ramp) from gas at
#   rest, so the start is a flow acceleration instead of a 100 m/s impulse.
# - the run is 140 us of physical time [13 ms], about 1,700 steps: the gas streams are
#   established and shear the sheet, whose tip leaves the lip, is stretched and reaches
#   the outlet at ~118 us. This viscous sheet (Oh ~ 1, viscous time rho_l h^2 / mu_l
#   ~ 1 ms) sheds its first droplet at ~98 us; from 136 us on 4-12 detached droplets of
#   D = 2-3.8 dx are in flight in each snapshot (measured: 142 droplet sightings in the
#   snapshots to 166 us). No statistically steady state is reached (the paper averages
#   over ~10 ms), and droplets this small are resolved by a few particles: the
#   statistics show the pipeline working, not the paper's spectra. The same run taken
#   on to 180 us (2,244 steps, 513 s): two gas particles of the swirling stream went
#   through the 3-dx slip wall of the cavity beside the outlet (163, 166 us) and were
#   excluded (4.7e-6 of the mass, booked in the mass balance; before the exclusion the
#   run stopped there), and 237 droplet sightings, up to 16 at once. 140 us keeps the
#   DAG near 8 minutes.
name: tiny_nozzle
dim: 3
dx: 1.0e-4
h_over_dx: 1.0
domain:
  lo: [-3.6e-3, -3.6e-3, -2.3e-3]
  hi: [3.6e-3, 3.6e-3, 2.2e-3]
  periodic: [false, false, false]
phases:
  # p_back: the same background pressure in both phases, about 2 rho_g U^2 at 100 m/s, so
  # the gas pressure stays positive under its dynamic swings (no tensile instability);
  # measured on the liquid-sheet case (config/validation/liquid-sheet.yaml). The outlet
  # holds it. [paper: 11 bar at the outlet; a background that large stiffens the particle
  # lattice against the capillary pressures of droplets resolved by a few particles]
  - {name: gas, preset: paper_gas, p_back: 3.0e5}
  - {name: liquid, preset: paper_liquid, p_back: 3.0e5, c: 100.0}   # c: see the header
physics:
  viscosity: true
  density: summation
  surface_tension: true
time:
  t_end: 1.4e-4
  output_interval: 2.0e-6
output:
  checkpoint_every: 200
  # probes in the shear layers beside the lip (spectra)
  probes: [[1.6e-3, 0.0, 0.3e-3], [0.0, 1.6e-3, 0.3e-3], [1.6e-3, 0.0, 0.8e-3], [0.6e-3, 0.0, 0.3e-3]]
post:
  axis: "z:0,0"
  r_bins: "0:2.7e-3:9"
  z_bins: "0:1.2e-3:6"
  momentum_z: [0.0, 1.2e-3]
  momentum_spacing: 0.3 mm
  ftle_t0: 2.0e-5
  ftle_window: 2.0e-5
  spectra_df: 2000.0
  u_ref: 100.0
geometry:
  source: nozzle
  gas_phase: gas
  liquid_phase: liquid
  mesh_size: 0.4 mm
  pack_iterations: 400    # [chosen default 300]: converges in ~200 (pinned, then released; residual stall)
  # [chosen] `airblast settle`: 1000 damped solver steps at rest, velocity x 0.99 each
  # (docs/packing.md, "Settling"): the quiescent restart's gas RMS 2.5e-3 -> 6.4e-4 c
  settle_steps: 1000
  settle_factor: 0.99
  nozzle:
    stage1_r_in: 0.3 mm
    stage1_r_out: 0.8 mm
    stage1_exit_r_out: 0.5 mm
    liquid_r_in: 1.0 mm
    liquid_r_out: 1.4 mm
    liquid_exit_r_in: 0.7 mm
    liquid_exit_r_out: 1.1 mm
    stage2_r_in: 1.6 mm
    stage2_r_out: 2.1 mm
    stage2_exit_r_in: 1.3 mm
    stage2_exit_r_out: 1.8 mm
    entrainment_r_in: 2.3 mm
    wall_thickness: 0.2 mm
    cavity_length: 1.2 mm
    cavity_diameter: 5.4 mm
    inlet_length: 0.3 mm
    converge_length: 0.6 mm
    exit_length: 0.3 mm
    lip_radius: 0.6 mm
    splitter_length: 0.3 mm
    liquid_extension: 0.4 mm
# Inlets (Table 2, case L2). Table 2's bulk velocities are taken at the nozzle exit
# (its Re_g = 73,330 is rho_g U D_h / mu_g with U = 100 m/s and D_h = 1 mm, the stage-2
# exit gap); each inlet's U is the exit value times A_exit / A_inlet (mass balance of a
# nearly incompressible flow): stage 1 100 x 0.785 / 1.728, stage 2 100 x 4.869 / 5.812,
# liquid 2 x 2.262 / 3.016 (areas in mm^2 of this scaled nozzle). Swirl S_w = +1 / -1
# (eq 12) at the inlets of stages 1 / 2; entrainment 40 m/s.
boundaries:
  - {name: inlet_stage1, type: inlet, phase: gas,
     velocity: {profile: turbulent, U: 45.4, swirl: 1.0, ramp: 1.0e-5}}
  - {name: inlet_liquid, type: inlet, phase: liquid,
     velocity: {profile: laminar, U: 1.5, ramp: 1.0e-5}}
  - {name: inlet_stage2, type: inlet, phase: gas,
     velocity: {profile: turbulent, U: 83.8, swirl: -1.0, ramp: 1.0e-5}}
  - {name: inlet_entrainment, type: inlet, phase: gas,
     velocity: {profile: uniform, U: 40.0, ramp: 1.0e-5}}
  - {name: outlet, type: outlet, phase: gas, pressure: 3.0e5}
