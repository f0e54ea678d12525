# Converge study: beam nodes at g*tau = 0.3 (tip angle at T = 5/g vs the finest rung)
scene: beam
model: full
material: {mu: 1.0, tau: 0.3}
growth: {rate: 1.0}
time: {end: 5.0, dt: 0.001}
beam: {scheme: trapezoid}
converge:
  vary: {beam.nodes: [20, 40, 80, 160]}
  tol: 1.0e-3
