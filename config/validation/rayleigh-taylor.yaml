# Rayleigh-Taylor instability, 2D (validation-data 1g; Cummins & Rudman 1999, Grenier
# et al. 2009, PySPH rayleigh_taylor.py): box 1 x 2, no-slip walls all round (Adami
# 2012), interface y = 1 - 0.15 sin(2 pi x), heavy rho = 1.8 above, light rho = 1
# below, g = 1 down, Re = 420 (nu = 1/210 both), c0 = 100 (Ma = 0.01), hdx = 1.2;
# Atwood 0.2857. Starts from the layered hydrostatic pressure. No surface tension.
# `--resolution N`: dx = 1 / N.
name: rayleigh-taylor
dim: 2
dx: 0.04
h_over_dx: 1.2
domain: {lo: [0.0, 0.0], hi: [1.0, 2.0], periodic: [false, false]}
# p_back = 5: the smallest round value above the pressure swings (hydrostatic head
# 1.8 g + 1.0 g = 2.8, dynamic rho V^2 = 1.8), so p > 0 (no tensile instability). A
# larger p_back stiffens the particle lattice: eq 5a's zeroth-order term
# -2 p_back V sum grad W resists lattice shear like an elastic solid of modulus ~p_back,
# far above the buoyancy stress (~0.1): measured at N = 15, p_back = 100 kept the spike
# at y = 0.88-0.89 from t = 1 to 5 (no instability), p_back = 5 let it reach 0.46 at
# t = 3 with the early growth 0.94 x the inviscid linear rate.
phases:
  - {name: light, rho0: 1.0, mu: 0.004761904761904762, gamma: 1.0, c: 100.0, p_back: 5.0}
  - {name: heavy, rho0: 1.8, mu: 0.008571428571428572, gamma: 1.0, c: 100.0, p_back: 5.0}
physics: {viscosity: true, gravity: [0.0, -1.0]}
time: {t_end: 5.0, output_interval: 0.1}
initial:
  fill: box
  phase: light
  walls: [{side: y-}, {side: y+}, {side: x-}, {side: x+}]
  regions: [{shape: sine, phase: heavy, axis: 1, along: 0, level: 1.0, amplitude: -0.15,
             wavelength: 1.0, side: above}]
