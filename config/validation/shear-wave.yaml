# 3D decaying shear wave u_x = U sin(2 pi z / L) in a periodic box; exact decay
# exp(-4 pi^2 nu t / L^2) (an exact Navier-Stokes solution: (u.grad)u = 0).
# L = 1 along z; the x and y extents are 10 dx (the flow does not depend on them,
# and periodic axes need >= 3 kernel radii). nu = 0.05 (Re = U L / nu = 20), c = 10 U.
# Scheme: the paper's summation density (eq 3) and Cole EOS, with the Morris et al.
# (1997) viscous term: on the initial Cartesian lattice at h = dx the paper's Cleary
# term (eq 5b) has a shear moment 12 % (3D) below the continuum's, so it decays the
# wave too slowly by a fixed-h/dx error that does not fall with dx (measured: 8.8 % at
# N = 20). That variant is the case `shear-wave-cleary`.
name: shear-wave
dim: 3
dx: 0.05           # resolution N = L / dx particles along z; set by --resolution
h_over_dx: 1.0
domain: {lo: [0.0, 0.0, 0.0], hi: [0.5, 0.5, 1.0], periodic: [true, true, true]}
phases:
  - {name: fluid, rho0: 1.0, mu: 0.05, gamma: 1.0, c: 10.0, p_back: 0.0}
physics:
  viscosity: true
  viscosity_model: morris
time: {t_end: 0.5, output_interval: 0.05}
initial:
  fill: box
  velocity: {profile: shear_wave, U: 1.0}
