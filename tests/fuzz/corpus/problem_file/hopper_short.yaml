model: planar_hopper
parameters: {body_mass: 10.0}
horizon: {steps: 3, dt: 0.05}
terrain:
  boxes: [{x_min: 0.5, x_max: 1.0, height: 0.2}]
friction: {mu: 0.8, model: pyramid}
initial:
  q: [0.0, 0.55, 0.0, 0.0, 0.55]
  v: [0, 0, 0, 0, 0]
final:
  q: [0.02, null, 0.0, 0.0, 0.55]
  tolerance: 0.05
costs:
  effort: [1.0e-2, 1.0e-4]
  force_rate: 1.0e-2
solver: {strategy: alm, backend: ipopt, time_limit: 5}
