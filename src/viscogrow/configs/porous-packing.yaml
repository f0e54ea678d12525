# A channel with a seeded random packing of grains (FEM): k_cell/k0 and the force on each grain vs g tau
scene: porous
model: fem
material: {eta: 1.0, tau: 0.03}
growth: {rate: 1.0}                 # g = 1: g*tau = tau
porous:
  half_width: 1.0
  slip: .inf
  mean_inflow: 1.0
  continuation_step: 0.015          # each run is continued in g tau from 0 in these steps
  geometry: grains
  grains: {porosity: 0.92, radius: 0.25, seed: 1, margin: 1.5}
  mesh: {length: 6.0, size: 0.25, grain_size: 0.05}
output: {dir: results/porous-packing}
sweep:
  material.tau: [0.0, 0.015, 0.03]
