# Step up onto an 8 cm box with a given trot (the phase-based variant, 59.9): 1 m forward in
# 2.4 s, the box's edge at x = 0.6 m, standing on it at the end. contact.foothold_margin keeps
# every pushing foot 3 cm (plus the 2 cm rounding) from a box's top edge: without it the plan put
# feet on the rounded edge, where the cone follows the diagonal normal, and MuJoCo's counterpart
# slipped off and tumbled (BENCHMARKS.md "Quadruped", rough terrain). 37 iterations, 0.8 s. A
# 0.1 m box stalls near its solution (3000 iterations, residuals about 1e-6, MuJoCo passes the
# last iterate); the box jump with a discovered gait and stairs are not solved yet
# (docs/quadruped.md).
model: quadruped
horizon: {steps: 48, dt: 0.05}
terrain:
  edge_radius: 0.02
  boxes: [{x_min: 0.6, x_max: 3.0, y_min: -1, y_max: 1, height: 0.08}]
friction: {mu: 0.8, model: cone}
contact:
  max_touchdown_speed: 1.0
  swing_clearance: 0.03
  foothold_margin: 0.03
  phases:
    - [0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.6]   # LF
    - [0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4]   # RF
    - [0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4]   # LH
    - [0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.6]   # RH
initial: {base: [0.0, 0.0, 0.45]}
final: {base: [1.0, 0.0, 0.53]}
solver: {strategy: alm, backend: ipopt}
