# Case L2 of Table 2 (Chaussonnet et al. 2020) on the paper's nozzle (paper_nozzle.yaml).
# Table 2's bulk velocities are taken at the nozzle exit (its Re_g = 73,330 is rho_g U D_h / mu_g
# with U = 100 m/s over the 1 mm stage-2 exit gap); each inlet's U below is the exit value times
# A_exit / A_inlet of Table 1: stage 1 x 3.142 / 18.85 mm^2, stage 2 x 6.126 / 10.84, liquid
# x 4.241 / 8.954. Swirl S_w,1 = 1, S_w,2 = -1 (eq 12) at the stage inlets.
extends: paper_nozzle.yaml
name: paper_L2
boundaries:
  - {name: inlet_stage1, type: inlet, phase: gas, velocity: {profile: turbulent, U: 16.67, swirl: 1.0, ramp: 0.1 ms}}
  - {name: inlet_liquid, type: inlet, phase: liquid, velocity: {profile: laminar, U: 0.947, ramp: 0.1 ms}}
  - {name: inlet_stage2, type: inlet, phase: gas, velocity: {profile: turbulent, U: 56.51, swirl: -1.0, ramp: 0.1 ms}}
  - {name: inlet_entrainment, type: inlet, phase: gas, velocity: {profile: uniform, U: 40.0, ramp: 0.1 ms}}
  - {name: outlet, type: outlet, phase: gas, pressure: 11 bar}   # section 5
