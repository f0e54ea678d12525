# The 2-D pore on a mesh (through-flow, no-slip): k two ways against the reduced model
# (by the multiplier p and by the mean axial stress), and v_y/<v_y> across the pore
scene: porous
model: fem
material: {eta: 1.0, tau: 0.1}
growth: {rate: 1.0}                 # g = 1: g*tau = tau
porous:
  half_width: 1.0
  slip: .inf
  mean_inflow: 1.0
  points: 32
  drive: through_flow
  outlet: developed
  mesh: {length: 4.0, size: 0.25}
output: {dir: results/porous-fem}
sweep:
  material.tau: [0.0, 0.1, 0.2, 0.3]
