# Frictionless channel across g*tau = 1: bounded stress below, exponential above (default study)
scene: channel
model: reduced
material: {mu: 1.0, tau: 1.0}
growth: {rate: 0.5}
time: {end: 40.0, dt: 0.01}
output: {dir: results/channel}
sweep:
  growth.rate: [0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.2, 1.5, 2.0]
