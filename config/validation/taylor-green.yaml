# 2D Taylor-Green vortex, Re = 100 (validation-data 1a; PySPH examples/taylor_green.py).
# Periodic unit box, U = 1, rho0 = 1, c = 10 U (Ma = 0.1), nu = U L / Re = 0.01, h = dx,
# quintic kernel. `airblast validate taylor-green --resolution N` sets dx = 1/N.
#
# Scheme: delta+-SPH (Sun et al. 2017) = continuity density with the delta-SPH
# diffusive term + particle shifting. The paper's summation density (eq 3) is not
# used here on purpose: at h = dx a lattice stretched by the flow's hyperbolic points
# changes sum(W) by 1-5 % (1.5x stretch: +1.2 %), which the EOS turns into pressure
# noise of c^2 * that, several times the flow's own pressure at Ma = 0.1; measured:
# max-velocity error ~15 % at t = 0.5, nx = 100 with shifting. `benchmarks/` reports
# both schemes.
name: taylor-green
dim: 2
dx: 0.01
h_over_dx: 1.0
domain: {lo: [0.0, 0.0], hi: [1.0, 1.0], periodic: [true, true]}
phases:
  - {name: fluid, rho0: 1.0, mu: 0.01, gamma: 1.0, c: 10.0, p_back: 0.0}
physics:
  viscosity: true
  density: continuity
  shifting: {enabled: true}
time: {t_end: 0.5, output_interval: 0.05}
initial:
  fill: box
  velocity: {profile: taylor_green, U: 1.0, pressure: true}
