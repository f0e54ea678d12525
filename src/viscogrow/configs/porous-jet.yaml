# The paper's fig:jet: a dead-end cavity (no-slip) filled by growth; g*tau = 5e-4 ... 0.5
# (0.5 is reached by the FEM's own continuation in g*tau; the steady branch ends at 0.518)
scene: porous
model: fem
material: {eta: 1.0, tau: 0.5}
growth: {rate: 1.0}                 # g = 1: g*tau = tau
porous:
  half_width: 1.0
  slip: .inf
  mean_inflow: 0.0
  continuation_step: 0.025
  drive: dead_end
  outlet: traction_free
  start: continuation
  mesh: {length: 8.0, size: 0.25}
output: {dir: results/porous-jet}
sweep:
  material.tau: [0.0005, 0.1, 0.3, 0.5]
