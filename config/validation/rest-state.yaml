# Periodic rest state: a perfect lattice at zero velocity must stay at rest to
# round-off for 10,000 steps (validation-data 0.2: sum V grad W = 0 on a lattice).
# Water-like phase of the paper's kind (gamma 7, c = 340 m/s), with a background
# pressure so every pair force is large and must still cancel.
name: rest-state
dim: 2
dx: 1.0e-4
h_over_dx: 1.0
domain: {lo: [0.0, 0.0], hi: [3.2e-3, 3.2e-3], periodic: [true, true]}
phases:
  - {name: liquid, rho0: 1233.0, mu: 0.2, gamma: 7.0, c: 340.0, p_back: 1.1e6}
physics:
  viscosity: true
time:
  t_end: 1.4705882352941178e-06   # 10,000 fixed steps of dt_fixed
  output_interval: 1.4705882352941178e-07
  dt_fixed: 1.4705882352941178e-10  # C1 h / c = 0.5 * 1e-4 / 340
initial:
  fill: box
output: {checkpoint_every: 5000}
