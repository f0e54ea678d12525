# Navier-slip pore: growing Stokes keeps k = k0; the paper's first-order k/k0(g*tau)
scene: darcy
model: exact
material: {eta: 1.0, tau: 0.2}      # eta = mu*tau; tau only enters the first-order curve
growth: {rate: 0.5}
darcy: {half_width: 1.0, slip: 10.0, mean_inflow: 1.0, points: 101, weissenberg_max: 0.35}
output: {dir: results/darcy}
sweep:
  growth.rate: [0.0, 0.5, 1.0]
