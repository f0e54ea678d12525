# The channel transition across g*tau = 1 on a Gmsh mesh (DOLFINx), against the closed form
scene: channel
model: fem
material: {mu: 1.0, tau: 1.0}
growth: {rate: 0.5}
time: {end: 12.0, dt: 0.05}
channel:
  mesh: {half_width: 1.0, length: 2.0, size: 0.5}
  boundaries:
    wall_left: {kind: frictionless}
    wall_right: {kind: frictionless}
    bottom: {kind: symmetry}
    top: {kind: traction_free}
  fem: {scheme: bdf2, linear_solver: mumps, probes: [[0.0, 1.0]], xdmf_every: 50}
output: {dir: results/channel-fem}
sweep:
  growth.rate: [0.5, 0.9, 1.0, 1.5]
