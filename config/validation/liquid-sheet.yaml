# Paper-like hard case: a liquid sheet (paper_liquid: rho 1233, mu 0.2 Pa s, sigma
# 0.0636, gamma 7, c 340) of thickness 0.4 mm between gas layers (paper_gas: rho 13.2,
# mu 18.61e-6, gamma 1, c 340; density ratio 93) moving at 100 m/s, in a periodic
# 2 mm x 2 mm box: the shear layer of the paper's atomizer lip (section 5). The
# requested time must run without NaN or blow-up, mass exactly conserved, energy
# bounded. `--resolution N`: dx = 2 mm / N.
name: liquid-sheet
dim: 2
dx: 1.0e-4
h_over_dx: 1.0
domain: {lo: [0.0, 0.0], hi: [2.0e-3, 2.0e-3], periodic: [true, true]}
phases:
  - {name: gas, preset: paper_gas, p_back: 1.0e4}
  - {name: liquid, preset: paper_liquid, p_back: 1.0e4}
physics: {viscosity: true, surface_tension: true}
time: {t_end: 1.0e-4, output_interval: 5.0e-6}
initial:
  fill: box
  phase: gas
  velocity: {profile: zero}
  regions:
    - {shape: band, phase: gas, axis: 1, lo: 0.0, hi: 2.0e-3, velocity: [100.0, 0.0]}
    - {shape: band, phase: liquid, axis: 1, lo: 0.8e-3, hi: 1.2e-3, velocity: [0.0, 0.0]}
