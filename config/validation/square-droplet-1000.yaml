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
# N = 40 (R/dx = 6.8) fails the parasitic Ca (< 1e-3): at t = 1, 9.8 % of the outer
# particles have another within 0.5 dx (down to 0.25 dx; `pairing_at_end`), the
# pairing instability of the quintic B-spline in the light phase, and they burst
# (outer |u| 0.28, drop |u| 0.013 at the interface). Measured at N = 40, t = 1, 1 thread:
#   kernel, h/dx       outer paired  Ca      Laplace  outer |u|max
#   quintic 1.3        9.8 %         2.7e-3  9.5 %    0.28     (this scene, 156 s)
#   quintic 1.0        -             3.5e-3  10.3 %   0.035    (153 s)
#   wendland_c2 1.3    0             1.9e-2  9.0 %    0.10     (84 s)
#   wendland_c2 1.6    0             1.3e-3  8.8 %    0.071    (93 s)
#   wendland_c2 1.95   0             8.2e-3  17.9 %   4.3      (100 s)
# Wendland C2 (free of pairing, Dehnen & Aly 2012) removes the pairs, but not the
# light phase's noise; none of these meets Ca < 1e-3 at R/dx = 6.8. The scene keeps
# the reference set-up (quintic, h = 1.3 dx), which passes at N = 60 and 80.
