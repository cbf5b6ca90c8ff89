# The flat task of quadruped_trot.yaml with TOWR's kind of input: a trot given as contact phases
# (59.9, the phase-based variant): the diagonal pairs LF+RH and RF+LH swing in turn, four 0.2 s
# swings each, standing 0.4-0.6 s at both ends. Per foot, durations in s alternating stance,
# swing, stance, ... from t = 0 (docs/problem_file.md). No complementarity is left: in stance a
# foot is on the ground and does not slip, in swing it carries no impulse.
model: quadruped
horizon: {steps: 48, dt: 0.05}
friction: {mu: 0.8, model: cone}
contact:
  max_touchdown_speed: 1.0
  swing_clearance: 0.03
  phases:
    - [0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.6]   # LF
    - [0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4]   # RF
    - [0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4]   # LH
    - [0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.6]   # RH
initial:
  base: [0.0, 0.0, 0.45]
final:
  base: [1.0, 0.0, 0.45]
solver: {strategy: alm, backend: ipopt}
