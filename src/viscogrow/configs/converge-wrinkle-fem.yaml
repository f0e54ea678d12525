# Converge study: the wrinkle FEM's mesh and time step together at g tau = 1 (max_t Y_k vs the finest rung)
scene: wrinkle
model: fem
material: {mu: 1.0, tau: 1.0}
growth: {rate: 1.0}
time: {end: 1.0, dt: 0.05}
wrinkle:
  thickness: 0.3
  wall_separation: 3.141592653589793
  drag: 0.3
  fem: {xdmf: false}
converge:
  vary:
    wrinkle.mesh.cells_along: [8, 16, 32]
    wrinkle.mesh.cells_across: [2, 4, 8]
    time.dt: [0.1, 0.05, 0.025]
  tol: 1.0e-2
