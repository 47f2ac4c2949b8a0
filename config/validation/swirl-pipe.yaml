# 3D swirling annular pipe flow, coarse: a laminar (annular Poiseuille) inlet with the
# paper's Rankine-like swirl (constant r u_theta, linear in the boundary layers) scaled to
# S_w = 0.5 by eq 12, in a no-slip annulus R_in = 0.4 m (a central rod, like the paper's
# swirl splitter) to R = 1 m, length 4 R, outlet at p = 0. U = 1 m/s, nu = 0.005 m^2/s
# (Re_D = 400: laminar, so the inlet's axial profile is the developed one), rho = 1,
# c = 10 m/s. The fluid starts with the inlet's velocity continued along the pipe (from
# rest, the axial profile would need the viscous time (gap/2)^2/nu = 18 s to develop).
# The swirl number in the sections 0.5, 1 and 2 R downstream of the inlet (time mean of the
# last flow-through) is compared with the inlet swirl after laminar viscous decay
# (pipeline/validation/swirl_pipe.py). `--resolution N` = particles per radius.
name: swirl-pipe
dim: 3
dx: 0.125
h_over_dx: 1.0
domain: {lo: [-1.5, -1.5, 0.0], hi: [1.5, 1.5, 4.0], periodic: [false, false, false]}
phases:
  - {name: fluid, rho0: 1.0, mu: 0.005, gamma: 1.0, c: 10.0}
physics:
  viscosity: true
  viscosity_model: morris
  density: continuity
time: {t_end: 12.0, output_interval: 1.0}
initial:
  fill: box
  velocity: {profile: inlet}
  pipe: {axis: z, centre: [0.0, 0.0, 0.0], radius: 1.0, inner_radius: 0.4}
boundaries:
  - name: inlet
    type: inlet
    axis: z
    position: 0.0
    normal: [0.0, 0.0, 1.0]
    region: {lo: [-1.0, -1.0, 0.0], hi: [1.0, 1.0, 0.0]}
    centre: [0.0, 0.0, 0.0]
    r_in: 0.4
    r_out: 1.0
    velocity: {profile: laminar, U: 1.0, swirl: 0.5}
  - name: outlet
    type: outlet
    axis: z
    position: 4.0
    normal: [0.0, 0.0, -1.0]
    region: {lo: [-1.0, -1.0, 4.0], hi: [1.0, 1.0, 4.0]}
    centre: [0.0, 0.0, 4.0]
    r_in: 0.4
    r_out: 1.0
    pressure: 0.0
output: {checkpoint_every: 2000}
