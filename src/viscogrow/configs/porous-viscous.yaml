# Navier-slip pore, growing Stokes (exact): k = k0 with and without growth
scene: porous
model: viscous
material: {eta: 1.0, tau: 0.2}      # eta = mu*tau; tau only enters the first-order curves
growth: {rate: 0.5}
porous: {half_width: 1.0, slip: 10.0, mean_inflow: 1.0, points: 101, weissenberg_max: 0.35}
output: {dir: results/porous-viscous}
sweep:
  growth.rate: [0.0, 0.5, 1.0]
