# Growing Stokes fluid (tau = 0) in a Navier-slip pore on a mesh: exact flow and Darcy's k0
scene: channel
model: fem
material: {eta: 1.0, tau: 0.0}
growth: {rate: 0.5}
time: {end: 0.1, dt: 0.1}      # viscous: the flow is instantaneous, one step suffices
channel:
  mesh: {half_width: 1.0, length: 1.0, size: 0.1}
  boundaries:
    wall_left: {kind: navier_slip, slip: 2.0}
    wall_right: {kind: navier_slip, slip: 2.0}
    # the exact developed profile v_y = (g y + v0) h(x), h = 1 + b (L^2 - 3 x^2)/(2 L),
    # b = xi/(L xi + 3 eta) = 0.4, v0 = 1; v_x = g (x - int_0^x h)
    bottom: {kind: inflow, velocity: ["0.5*(x - (x + 0.2*(x - x**3)))", "(0.5*y + 1)*(1 + 0.2*(1 - 3*x**2))"]}
    top: {kind: inflow, velocity: ["0.5*(x - (x + 0.2*(x - x**3)))", "(0.5*y + 1)*(1 + 0.2*(1 - 3*x**2))"]}
  fem: {scheme: euler, xdmf_every: 1}
output: {dir: results/stokes-slip}
