# TOWR's monoped task on this hopper: hop 1 m forward on flat ground in 2 s,
# from rest to rest. No contact schedule is given: the optimizer decides when
# the foot is on the ground.
model: planar_hopper
horizon: {steps: 40, dt: 0.05}
friction: {mu: 0.8, model: cone}
initial:
  q: [0.0, 0.55, 0.0, 0.0, 0.55]   # x, z, pitch, hip, leg
  v: [0, 0, 0, 0, 0]
final:
  q: [1.0, null, 0.0, 0.0, 0.55]   # height free: standing follows from v = 0 and the contact
  v: [0, 0, 0, 0, 0]
costs:
  effort: [1.0e-2, 1.0e-4]          # hip torque (N m)^2 s, leg force N^2 s
  force_rate: 1.0e-2
solver: {strategy: relax, backend: ipopt}
