# ball_throw.yaml with the midpoint variational integrator (59.5). With semi-implicit Euler
# the throw ends 8 cm short in MuJoCo (footfall-verify); with this one the relax, fb and alm
# plans pass (BENCHMARKS.md, "Physics"), since an impulse acts only where the contact is closed
# at both ends of its step (before, fb's plan stopped the ball sideways 11 cm in the air).
#
# A ball (point mass, radius 0.1 m) thrown from 1 m height must come to rest
# on the ground at x = 2 m after 1.2 s. The launch velocity is free; the cost is
# its square. The optimizer discovers flight -> touchdown -> sliding -> rest.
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
costs:
  launch: 1.0
solver: {strategy: relax, backend: ipopt}
