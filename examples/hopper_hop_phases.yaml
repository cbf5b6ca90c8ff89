# hopper_hop_towr.yaml with a given gait: the phase-based variant in TOWR's manner (59.9). The
# contact schedule (stance 0.8 s, flight 0.4 s, stance 0.8 s) replaces the complementarity: with
# slip: none no pair is left, and one smooth NLP is solved from TOWR's heuristic start (feet at
# footholds, initial_guess: footholds): 47 iterations, 0.7 s, where the contact-implicit hop
# takes 3500 iterations and 44 s to discover its own three-flight gait; this gait's plan also
# costs less, 3.80 against 4.14. A schedule that does not fit the task
# gives a worse plan or none (0.7/0.6/0.7 s: valid, but MuJoCo tracks it 6 cm off; TOWR's first
# schedule for the block ends in restoration failure). footfall-solve --phases-from plan.json takes the schedule of a
# discovered plan instead (docs/problem_file.md, "Phase-based variant").
model: planar_hopper
horizon: {steps: 100, dt: 0.02, integrator: variational_midpoint}
friction: {mu: 0.8, model: cone}
contact:
  slip: none
  max_touchdown_speed: 1.5
  swing_clearance: 0.03
  phases: [[0.8, 0.4, 0.8]]   # s: stance, flight, stance (TOWR's ee_phase_durations)
initial:
  q: [0.0, 0.55, 0.0, 0.0, 0.55]   # x, z, pitch, hip, leg
  v: [0, 0, 0, 0, 0]
final:
  q: [1.0, null, 0.0, 0.0, 0.55]
  v: [0, 0, 0, 0, 0]
  standing: [true]
  hold: 0.1
costs:
  effort: [1.0e-2, 1.0e-4]
  force_rate: 1.0e-2
solver: {strategy: relax, backend: ipopt, initial_guess: footholds}   # TOWR's heuristic start
