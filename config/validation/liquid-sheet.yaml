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
  # p_back of eq 7 >= 2 rho_g U^2 (2.6e5 Pa): the 100 m/s gas's pressure swings
  # (~ rho_g U^2 = 1.3e5 Pa) then keep p > 0 everywhere, so eq 5a stays out of the
  # tensile instability (Monaghan 2000; Adami, Hu & Adams 2010 sec. 4 choose p_back
  # the same way). Measured at N = 20: p_back = 1e4 Pa let the gas go to p < 0 and
  # turn to a 25 m/s rms particle noise with 15 % density errors; 3e5 Pa: 2 m/s, 0.5 %.
  # The same p_back on both sides keeps the rest state at equal pressures.
  - {name: gas, preset: paper_gas, p_back: 3.0e5}
  - {name: liquid, preset: paper_liquid, p_back: 3.0e5}
physics: {viscosity: true, surface_tension: true}
time: {t_end: 1.0e-4, output_interval: 5.0e-6}
initial:
  fill: box
  phase: gas
  velocity: {profile: zero}
  regions:
    - {shape: band, phase: gas, axis: 1, lo: 0.0, hi: 2.0e-3, velocity: [100.0, 0.0]}
    - {shape: band, phase: liquid, axis: 1, lo: 0.8e-3, hi: 1.2e-3, velocity: [0.0, 0.0]}
