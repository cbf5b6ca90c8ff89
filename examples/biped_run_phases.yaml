# The five-link biped runs: 1 m in 1.6 s from rest to rest with a given running gait, the
# phase-based variant (59.9). After 0.2 s of double support the feet alternate in single stances
# of 0.2 s with a flight of 0.1 s between them (both feet off the ground), three
# times, then the biped stops in double support. From TOWR's heuristic start (initial_guess:
# footholds) it is one smooth NLP: 124 iterations, 3.7 s (from the straight line 183, 5.7 s), and
# MuJoCo's biped follows it within 2 cm (BENCHMARKS.md, "Phase-based variant"). The same gait for
# 1.4 m is valid but MuJoCo's biped does not finish it. A run whose gait emerges without a
# schedule (biped_run.yaml in issue 14) is not found yet.
model: planar_biped
horizon: {steps: 80, dt: 0.02, integrator: variational_midpoint}
friction: {mu: 0.8, model: cone}
contact:
  slip: none
  max_touchdown_speed: 1.0
  swing_clearance: 0.03
  # s, per foot (left, right): stance, swing, stance, ... Both feet swing over 0.4-0.5, 0.7-0.8
  # and 1.0-1.1 s: three flights of 0.1 s between single stances of 0.2 s.
  phases: [[0.2, 0.3, 0.2, 0.4, 0.5], [0.4, 0.4, 0.2, 0.3, 0.3]]
initial:
  q: [0.0, 0.74, 0.0, -0.5368078184, 0.6736297235, -0.1368219052, 0.6736297235]  # x, z, pitch, hip/knee left, right
  v: [0, 0, 0, 0, 0, 0, 0]
final:
  q: [1.0, null, 0.0, -0.5368078184, 0.6736297235, -0.1368219052, 0.6736297235]
  v: [0, 0, 0, 0, 0, 0, 0]
  standing: [true, true]
  hold: 0.1
costs:
  effort: [1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3]
  force_rate: 1.0e-2
solver: {strategy: relax, backend: ipopt, initial_guess: footholds}   # TOWR's heuristic start
