# Small-angle growing beam: shape independent of g*tau, load between viscous and Euler limits
scene: beam
model: small-angle
material: {mu: 1.0, tau: 1.0}
growth: {rate: 1.0}
time: {end: 0.5, dt: 0.005}
beam: {length: 1.0, bending_modulus: 1.0}
output: {dir: results/beam-small-angle}
sweep:
  material.tau: [0.1, 1.0, 100.0]
