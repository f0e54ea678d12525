# Converge study: BDF2 time step of the FEM channel against the closed form (order 2)
scene: channel
model: fem
material: {mu: 1.0, tau: 1.0}
growth: {rate: 0.5}
time: {end: 1.0, dt: 0.05}
channel:
  mesh: {half_width: 1.0, length: 2.0, size: 1.0}
  fem: {scheme: bdf2, xdmf: false}
converge:
  vary: {time.dt: [0.1, 0.05, 0.025, 0.0125]}
  tol: 1.0e-4
