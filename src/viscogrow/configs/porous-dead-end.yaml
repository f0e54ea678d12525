# A dead-end pore filled by growth alone (v = 0 through the closed end y = 0)
scene: porous
model: fem
material: {eta: 1.0, tau: 0.1}
growth: {rate: 1.0}
porous:
  half_width: 1.0
  slip: .inf
  mean_inflow: 0.0
  drive: dead_end
  outlet: traction_free
  mesh: {length: 4.0, size: 0.25}
output: {dir: results/porous-dead-end}
sweep:
  material.tau: [0.0, 0.1, 0.3]
