# 2D plane channel with a laminar inlet and a constant-pressure outlet (validation-data
# 1h): H = 1 m, L = 5 H, bulk velocity 1 m/s, nu = 0.1 m^2/s (Re = 10), rho = 1.
# Inlet: parabolic u = 6 U y/H (1 - y/H); outlet: p = 0; no-slip walls.
# Exact steady state: the parabola everywhere, dp/dx = -12 mu U / H^2 = -1.2 Pa/m.
# c = 30 m/s = 20 u_max, from Morris, Fox & Zhu 1997's c^2 >= max(U^2, F L) / delta with
# delta = 1 % density variation: the 6 Pa pressure drop needs c >= 24.5 m/s. At c = 15
# (10 u_max, the Mach rule alone) the density fell 2.7 % along the channel, the volume
# flux rose by as much, and the outlet profile was 2.0 / 3.6 % off at N = 10 / 20.
# 20 flow-through times (t_end = 20 L / U). Morris viscous term (lattice-exact, see
# shear-wave.yaml); continuity density with the delta-SPH term. `--resolution N` =
# particles across H.
name: open-channel
dim: 2
dx: 0.1
h_over_dx: 1.0
domain: {lo: [0.0, 0.0], hi: [5.0, 1.0], periodic: [false, false]}
phases:
  - {name: fluid, rho0: 1.0, mu: 0.1, gamma: 1.0, c: 30.0}
physics:
  viscosity: true
  viscosity_model: morris
  density: continuity     # delta-SPH: smoother pressure than summation at the open ends
time: {t_end: 100.0, output_interval: 1.25}
initial:
  fill: box
  walls: [{side: y-}, {side: y+}]
boundaries:
  - name: inlet
    type: inlet
    axis: x
    position: 0.0
    normal: [1.0, 0.0]
    region: {lo: [0.0, 0.0], hi: [0.0, 1.0]}
    velocity: {profile: laminar, U: 1.0}
  - name: outlet
    type: outlet
    axis: x
    position: 5.0
    normal: [-1.0, 0.0]
    region: {lo: [5.0, 0.0], hi: [5.0, 1.0]}
    pressure: 0.0
output: {checkpoint_every: 5000}
