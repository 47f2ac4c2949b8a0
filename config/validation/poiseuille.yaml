# 2D Poiseuille flow between plates, body-force driven, started from rest
# (Morris, Fox & Zhu 1997; validation-data 1b): nu = 1e-6 m^2/s, rho = 1000 kg/m^3,
# plate spacing L = 1 mm, F = 1e-4 m/s^2 along x, periodic in x; u_max = F L^2 / (8 nu)
# = 1.25e-5 m/s. c = 10 u_max keeps Ma = 0.1 (Morris's choice of a low c; dt is set by
# viscosity, C2 of eq 9). No-slip walls by the Adami 2012 / Takeda-Morris virtual
# velocity (solver.terms.walls). Viscous term: Morris 1997 (the paper's eq 5b has a
# 17 % shear-moment error on a lattice at h = dx, see shear-wave.yaml).
# `--resolution N` = particles across the gap; x extent 10 dx.
name: poiseuille
dim: 2
dx: 5.0e-5
h_over_dx: 1.0
domain: {lo: [0.0, 0.0], hi: [5.0e-4, 1.0e-3], periodic: [true, false]}
phases:
  - {name: water, rho0: 1000.0, mu: 1.0e-3, gamma: 1.0, c: 1.25e-4}
physics:
  viscosity: true
  viscosity_model: morris
  gravity: [1.0e-4, 0.0]
time: {t_end: 1.0, output_interval: 0.0225}
initial:
  fill: box
  walls: [{side: y-}, {side: y+}]
