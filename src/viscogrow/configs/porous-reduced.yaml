# Pore permeability vs g*tau from the derived 1-D model (no-slip), beside the paper's first order
scene: porous
model: reduced
material: {eta: 1.0, tau: 0.1}
growth: {rate: 1.0}                 # g = 1: g*tau = tau
porous: {half_width: 1.0, slip: .inf, mean_inflow: 1.0, points: 32}
output: {dir: results/porous-reduced}
sweep:
  material.tau: [0.05, 0.1, 0.2, 0.3, 0.4, 0.5]
