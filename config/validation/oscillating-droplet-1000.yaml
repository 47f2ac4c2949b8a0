# Oscillating droplet at density ratio 1000 (validation-data 1f, PySPH
# capillary_wave.py variant): rho_drop = 1, rho_out = 0.001, nu_drop = 0.05,
# nu_out = 0.0005 (mu_out = 5e-7). Lamb (2D, n = 2): T = 0.2295.
extends: oscillating-droplet.yaml
name: oscillating-droplet-1000
phases:
  - {name: outer, rho0: 0.001, mu: 5.0e-7, gamma: 1.0, c: 20.0, p_back: 10.0, sigma: 0.0}
  - {name: drop, rho0: 1.0, mu: 0.05, gamma: 1.0, c: 20.0, p_back: 10.0, sigma: 1.0}
