# The five-link biped (RABBIT's parameters, docs/problem_file.md) walks 1 m forward in 2 s on
# flat ground, from standing on both feet (0.3 m apart, the left one ahead) to the same stance
# 1 m on. No contact schedule is given: which foot swings, when, and how many steps the
# optimizer finds for itself (59.4). The feet do not slide while they push (slip: none), land no
# faster than 1 m/s, and a foot moving along the ground keeps 3 cm above it (swing_clearance).
# Without the clearance the plan shuffled its feet 1-3 mm above the ground and MuJoCo's feet
# scuffed it: the referee's biped fell (base error 55 cm). With it: solved (valid) in 250 s,
# three steps, and the referee passes, tracking within 2.2 cm (BENCHMARKS.md, "Legged robots";
# picture: docs/pictures/biped_walk.svg). The poses are
# exact inverse kinematics of the legs (hip 0.74 m above feet at x -+ 0.15 m).
model: planar_biped
horizon: {steps: 100, dt: 0.02, integrator: variational_midpoint}
friction: {mu: 0.8, model: cone}
contact: {slip: none, max_touchdown_speed: 1.0, swing_clearance: 0.03}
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
