# A channel with one grain on its axis (FEM): k_cell/k0 and the drag on the grain vs g tau
scene: porous
model: fem
material: {eta: 1.0, tau: 0.1}
growth: {rate: 1.0}                 # g = 1: g*tau = tau
porous:
  half_width: 1.0
  slip: .inf
  mean_inflow: 1.0
  continuation_step: 0.025          # each run is continued in g tau from 0 in these steps
  geometry: grains
  grains: {positions: [[0.0, 2.0, 0.3]]}
  mesh: {length: 4.0, size: 0.25, grain_size: 0.05}
output: {dir: results/porous-grain}
sweep:
  material.tau: [0.0, 0.05, 0.1]
