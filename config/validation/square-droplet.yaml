# Square droplet relaxing to a circle, 2D (validation-data 1e; PySPH
# surface_tension/square_droplet.py after Morris 2000 / Adami, Hu & Adams 2010):
# periodic unit box, square 0.35 < x, y < 0.65 (side 0.3, R_eq = 0.3 / sqrt(pi) =
# 0.16926, Laplace jump sigma / R_eq = 5.908 in 2D), rho = 1 both phases, sigma = 1,
# nu = 0.2, hdx = 1.3 (the reference set-up; the paper's h = dx gives a noisier
# curvature, see solver/terms/surface_tension.py). `--resolution N`: dx = 1 / N.
# c0 = 30, not the reference's 20: the jump compresses the drop by Delta p / (rho c^2),
# 1.5 % at c = 20 (measured area -1.3 %, over the 1 % tolerance); c >= 10 sqrt(Delta p /
# rho) = 24.3 keeps it under 1 % (measured -0.60 %). At N = 80 the viscous limit of eq 9
# still sets dt, so the run costs no more steps there.
# p_back keeps the outer phase in compression (no tensile voids at the corners).
name: square-droplet
dim: 2
dx: 0.0125
h_over_dx: 1.3
domain: {lo: [0.0, 0.0], hi: [1.0, 1.0], periodic: [true, true]}
phases:
  - {name: outer, rho0: 1.0, mu: 0.2, gamma: 1.0, c: 30.0, p_back: 10.0, sigma: 1.0}
  - {name: drop, rho0: 1.0, mu: 0.2, gamma: 1.0, c: 30.0, p_back: 10.0, sigma: 1.0}
physics: {viscosity: true, surface_tension: true}
# C2 = 0.09 instead of the paper's 0.25: at nu = 0.2 the viscous limit of eq 9 sets dt,
# and the Cleary operator (eq 5b, K = 8) has a grid-scale eigenvalue 10.4 nu / h^2
# (2.7 x Morris's), while the predictor-corrector with the predicted velocity in the
# viscous term is stable for lambda dt < 1: C2 < 0.096 (solver/timestep.py). Measured
# at N = 40: C2 = 0.25 grows a corner mode (|a| x 2 every 5 steps, max|u| 0.8 at t = 1,
# Laplace error 18 %); C2 = 0.09: max|u| 2e-3, Laplace error 9.5 % (with eq. 20's scalar
# curvature; 1.1 % with the corrected divergence, solver/terms/surface_tension.py).
time: {t_end: 1.0, output_interval: 0.05, C2: 0.09}
initial:
  fill: box
  phase: outer
  regions: [{shape: box, phase: drop, lo: [0.35, 0.35], hi: [0.65, 0.65]}]
