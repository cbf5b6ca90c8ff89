model: bouncing_ball
parameters: {mass: 1.0, radius: 0.1}
horizon: {steps: 3, dt: 0.1}
friction: {mu: 0.5, model: cone}
initial:
  q: [0.0, 0.5]
  v: [1.0, 0.0]
final:
  q: [null, null]
costs:
  launch: 1.0
solver: {strategy: relax, backend: ipopt}
