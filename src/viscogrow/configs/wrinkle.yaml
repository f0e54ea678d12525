# Wrinkling layer between frictionless walls: max amplitude peaks near g*tau ~ 1 (SI fig:curves)
scene: wrinkle
model: reduced
material: {mu: 1.0, tau: 1.0}
growth: {rate: 1.0}
time: {end: 6.0, dt: 0.01}
wrinkle: {thickness: 0.1, wall_separation: 3.141592653589793, mode_number: 1, drag: 0.1}
output: {dir: results/wrinkle}
# g*tau from 0.01 to 100 at tau = 1, each run to g t = 6 with 600 output steps
sweep:
  growth.rate: {start: 0.01, stop: 100.0, num: 17, log: true}
  time.end: {start: 600.0, stop: 0.06, num: 17, log: true}
  time.dt: {start: 1.0, stop: 0.0001, num: 17, log: true}
  combine: zip
