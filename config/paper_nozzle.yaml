# The paper's nozzle and set-up (Chaussonnet et al. 2020, sections 4-5, Tables 1-2), the
# common base of paper_G / paper_L1 / paper_L2 (each `extends:` it and adds its inlets).
# dx = 33.33 um as Table 2's runs (about 68 M particles); not run here: see
# `airblast estimate config/paper_L2.yaml` and `snakemake -n --configfile config/paper_L2.yaml`.
# Geometry: Table 1 radii and Fig 6 walls (the schema's defaults, [paper]); duct lengths
# and the lip curvature are not given by the paper (schema defaults, [chosen]).
name: paper_nozzle
dim: 3
dx: 33.33 um
h_over_dx: 1.0
domain:
  lo: [-6.6e-3, -6.6e-3, -6.5e-3]
  hi: [6.6e-3, 6.6e-3, 15.5e-3]
  periodic: [false, false, false]
# Background pressure: the outlet's 11 bar (section 5), so pressures are absolute and stay
# positive (no tensile instability; the tiny nozzle and the liquid-sheet case use 3e5 Pa,
# about 2 rho_g U^2, since a large background stiffens the particle lattice against the
# capillary pressure of droplets a few particles across).
phases:
  - {name: gas, preset: paper_gas, p_back: 11 bar}
  - {name: liquid, preset: paper_liquid, p_back: 11 bar}
physics:
  viscosity: true
  density: summation
  surface_tension: true
time:
  t_end: 13 ms          # section 5: 13 ms of physical time
  output_interval: 20 us
output:
  checkpoint_every: 5000
  probes: [[1.8e-3, 0.0, 1.0e-3], [1.8e-3, 0.0, 3.0e-3], [0.0, 1.8e-3, 3.0e-3], [2.5e-3, 0.0, 6.0e-3]]
  probe_every: 10
geometry:
  source: nozzle
  gas_phase: gas
  liquid_phase: liquid
  mesh_size: 0.2 mm
post:
  axis: "z:0,0"
  r_bins: "0:6.2e-3:31"     # 200 um crowns (Figs 17-22)
  z_bins: "0:15e-3:75"
  momentum_z: [0.0, 15.0e-3]
  momentum_spacing: 1 mm    # Fig 9
  ftle_t0: 10 ms
  ftle_window: 0.5 ms
  spectra_df: 25.0          # section 6: 22-25 Hz by zero padding
  average_first: 0
  u_ref: 100.0
