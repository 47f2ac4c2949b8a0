# Square droplet, density and viscosity ratio 1000 (validation-data 1e, "repeat with
# density ratio 1000 as in Adami 2010"): outer rho = 0.001, mu = 2e-4 (same nu). The
# outer phase carries no sigma of its own (like the paper's gas preset), so the C3
# limit of eq 9 is the drop's; the pair's sigma is max(sigma_a, sigma_b) = 1.
extends: square-droplet.yaml
name: square-droplet-1000
phases:
  - {name: outer, rho0: 0.001, mu: 2.0e-4, gamma: 1.0, c: 948.7, p_back: 10.0, sigma: 0.0}
  - {name: drop, rho0: 1.0, mu: 0.2, gamma: 1.0, c: 30.0, p_back: 10.0, sigma: 1.0}
# c = 30 in the drop as in square-droplet.yaml (its own Laplace jump compresses it by
# under 1 %), and c_outer = 30 sqrt(1000) = 948.7 gives both phases the same stiffness
# rho0 c^2 (as in Adami 2010): with equal c the light phase compresses by 50 % and the
# run diverges at t = 0.36 (measured, N = 20, c = 20). This makes dt ~30x smaller.
physics:
  # Adami 2010's interface pressure (solver/terms/interface.py), which this case was
  # run with: the light phase does not feel the drop's pressure. Measured at N = 40,
  # c = 20: the Hu & Adams 2006 form left |u|max = 0.095 (Ca 0.019 with the drop's mu)
  # at t = 1; this one 9.4e-3, in the drop.
  interface_pressure: density_weighted
