# 2D Taylor-Green vortex, Re = 100 (validation-data 1a; PySPH examples/taylor_green.py).
# Periodic unit box, U = 1, rho0 = 1, c = 10 U (Ma = 0.1), nu = U L / Re = 0.01.
name: taylor-green
dim: 2
dx: 0.01            # nx = 100; `airblast validate taylor-green --resolution N` sets dx = 1/N
h_over_dx: 1.0
domain: {lo: [0.0, 0.0], hi: [1.0, 1.0], periodic: [true, true]}
phases:
  - {name: fluid, rho0: 1.0, mu: 0.01, gamma: 1.0, c: 10.0, p_back: 0.0}
physics:
  viscosity: true
  shifting: {enabled: true}
time: {t_end: 0.5, output_interval: 0.05}
initial:
  fill: box
  velocity: {profile: taylor_green, U: 1.0}
