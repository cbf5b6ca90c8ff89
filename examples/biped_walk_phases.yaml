# biped_walk.yaml with a given gait: the phase-based variant (59.9). The gait is the one the
# contact-implicit walk discovers (`footfall-solve --phases-from` of its plan): the left foot swings
# first for 0.2 s, the right for 0.4 s, the left for 0.74 s and the right for 0.42 s, with double
# support in between, so the biped takes four steps. From the straight line one smooth NLP
# reaches the discovered walk's plan (cost 4.6177) in 189 iterations and 6.2 s, where discovering
# it takes 6870 iterations and 240 s; MuJoCo's biped follows it within 2.2 cm (BENCHMARKS.md,
# "Phase-based variant"). TOWR's heuristic start (initial_guess: footholds) took 209 iterations
# here. Four steps of 0.4 s chosen by hand did not give a plan MuJoCo finishes.
model: planar_biped
horizon: {steps: 100, dt: 0.02, integrator: variational_midpoint}
friction: {mu: 0.8, model: cone}
contact:
  slip: none
  max_touchdown_speed: 1.0
  swing_clearance: 0.03
  # s, per foot (left, right): stance, swing, stance, ... from t = 0 (a leading 0: in swing first)
  phases: [[0.0, 0.2, 0.44, 0.74, 0.62], [0.2, 0.4, 0.82, 0.42, 0.16]]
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
solver: {strategy: relax, backend: ipopt}
