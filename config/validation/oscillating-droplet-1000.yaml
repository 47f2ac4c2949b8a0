# Oscillating droplet at density ratio 1000 (validation-data 1f, PySPH
# capillary_wave.py variant): rho_drop = 1, rho_out = 0.001, nu_drop = 0.05,
# nu_out = 0.0005 (mu_out = 5e-7). Lamb (2D, n = 2): T = 0.2295; linear viscous normal
# mode (the reference): T = 0.2367.
extends: oscillating-droplet.yaml
name: oscillating-droplet-1000
# h = dx, as in the reference's ratio-1000 variant (hdx = 1.0), and p_back = 100 (20 x the
# Laplace jump sigma / R = 5). At the ratio-1 case's h = 1.5 dx the light phase paired up
# (the quintic's vanishing gradient at r -> 0 with ~64 neighbours): at N = 40, t = 0.5,
# 29 % of the outer particles had a neighbour within 0.3 dx (down to 0.002 dx), and the
# drop was over-damped (amplitude ratio of successive maxima 0.045 against the mode's
# 0.38, period +6.1 %); with the outer phase viscosity raised to 5e-5 two outer particles
# merged (1e-13 dx apart) and the run diverged at t = 0.39. Measured at N = 40 (R/dx = 8):
#   h/dx  p_back  period   amplitude ratio  outer particles within 0.3 dx
#   1.5    10     +6.1 %   0.045            29 %
#   1.5   100     +1.6 %   0.18             79 %
#   1.5   400     +2.8 %   0.27             89 %
#   1.0    10    +10.2 %   0.32              0
#   1.0   100     -5.0 %   0.28              0
# With this set-up at N = 30 / 60 / 120 (R/dx = 6 / 12 / 24): -5.5 / -0.7 / -2.0 %
# (22 / 139 / 558 s on 2 threads); still over-damped, amplitude ratio 0.15 / 0.22 / 0.22.
h_over_dx: 1.0
phases:
  - {name: outer, rho0: 0.001, mu: 5.0e-7, gamma: 1.0, c: 632.5, p_back: 100.0, sigma: 0.0}
  - {name: drop, rho0: 1.0, mu: 0.05, gamma: 1.0, c: 20.0, p_back: 100.0, sigma: 1.0}
# c_outer = 20 sqrt(1000) = 632.5 gives both phases the same stiffness rho0 c^2 (as in
# Adami 2010): with c = 20 in both, the light phase compresses by 50 % and the run
# diverges at t = 0.36 (measured, N = 20, square droplet). This makes dt ~30x smaller.
