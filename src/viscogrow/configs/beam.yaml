# Growing viscoelastic beam, paper Fig. 1: snaps and a tip-angle staircase at g*tau ~ 1
scene: beam
model: full
material: {mu: 1.0, tau: 1.0}
growth: {rate: 1.0}           # g = 1: time in units of 1/g, g*tau = tau
time: {end: 5.0, dt: 0.001}   # T = 5/g; dt is the first step of the adaptive stepper
# error-controlled trapezoidal steps (tip angles within ~1e-3 rad of fixed dt = 1e-3,
# ~16x fewer steps); every accepted step stored
beam: {length: 1.0, bending_modulus: 1.0, nodes: 80, scheme: trapezoid, constraint: spring,
       adaptive: true, tolerance: 1.0e-4, output_every: 1}
output: {dir: results/beam}
sweep:
  material.tau: [0.1, 0.2, 0.3, 0.5, 0.7, 1, 1.5, 2, 3, 5, 7, 10, 15, 20, 50, 100]
