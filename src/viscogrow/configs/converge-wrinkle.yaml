# Converge study: the wrinkle ODE's tolerance at g*tau = 1 (max amplitude vs the finest rung)
scene: wrinkle
model: reduced
material: {mu: 1.0, tau: 1.0}
growth: {rate: 1.0}
time: {end: 6.0, dt: 0.01}
converge:
  vary: {wrinkle.rtol: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6, 1.0e-8, 1.0e-10]}
  tol: 1.0e-5
