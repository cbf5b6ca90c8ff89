# Base of the hopper-platform families (examples/families/*.yaml, docs/warmstart_family.md):
# the semi-implicit Euler platform task at dt 0.05 (as tests/fixtures/hopper_platform_euler.yaml),
# kept here so that the families do not change when the fixture does. The families set the platform height and the forward distance.
model: planar_hopper
horizon: {steps: 30, dt: 0.05}
terrain:
  edge_radius: 0.01
  boxes:
    - {x_min: 0.6, x_max: 3.0, height: 0.5}
friction: {mu: 0.8, model: cone}
initial:
  q: [0.0, 0.55, 0.0, 0.0, 0.55]
  v: [0, 0, 0, 0, 0]
final:
  q: [1.0, null, 0.0, 0.0, 0.55]   # height follows from standing on the platform
  v: [0, 0, 0, 0, 0]
  contact_x: [[0.8, 1.2]]
costs:
  effort: [1.0e-2, 1.0e-4]
  force_rate: 1.0e-2
solver: {strategy: relax, backend: ipopt}
