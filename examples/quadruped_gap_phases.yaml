# Cross a 0.15 m gap between two stepping stones with a given trot (the phase-based variant,
# 59.9): 1 m forward in 2.4 s, no ground under the gap (terrain.ground: false), every foot that
# pushes on a stone's top 5 cm or more from its rounded edge (contact.foothold_margin plus the
# edge radius). The footholds are the optimizer's; the start puts each stance at its nominal
# foothold moved off the gap (docs/quadruped.md). Solved and passing MuJoCo in about 30
# iterations, 0.6 s (BENCHMARKS.md "Quadruped", rough terrain).
model: quadruped
horizon: {steps: 48, dt: 0.05}
terrain:
  ground: false
  edge_radius: 0.02
  boxes: [{x_min: -1.0, x_max: 0.45, y_min: -1, y_max: 1, height: 0.0},
          {x_min: 0.6, x_max: 3.0, y_min: -1, y_max: 1, height: 0.0}]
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
final: {base: [1.0, 0.0, 0.45]}
solver: {strategy: alm, backend: ipopt}
