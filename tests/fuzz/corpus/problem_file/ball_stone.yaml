# A ball (point mass, radius 0.1 m) thrown from 1 m height must come to rest
# on the ground at x = 2 m after 1.2 s. The launch velocity is free; the cost is
# its square. The optimizer discovers flight -> touchdown -> rest (alm lands early and slides,
# cost 12.19; relax and fb land at x = 2 m and stick, cost 23.4 and 27.1).
# The midpoint variational integrator (59.5): relax, fb and alm plans pass footfall-verify
# (BENCHMARKS.md, "Physics"). With semi-implicit Euler (integrator: semi_implicit_euler) the
# throw ends 8 cm short in MuJoCo: its position update is first order, h^2 g / 2 = 0.8 cm off
# per step of flight.
model: bouncing_ball
parameters: {mass: 1.0, radius: 0.1}
horizon: {steps: 30, dt: 0.04, integrator: variational_midpoint}
friction: {mu: 0.5, model: cone}
initial:
  q: [0.0, 1.0]
  v: [null, null]      # free: the throw is a decision
  v_bound: [10, 10]
final:
  q: [2.0, null]
  v: [0.0, 0.0]
  standing: [true]
costs:
  launch: 1.0
solver: {strategy: relax, backend: ipopt}
terrain: {ground: false, boxes: [{x_min: 1.7, x_max: 2.3, height: 0.0}]}
