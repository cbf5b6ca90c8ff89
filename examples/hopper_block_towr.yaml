# TOWR's block task for the monoped: onto a 0.5 m block whose edge is 0.6 m ahead, standing on
# it at x = 1 m after 2 s, with TOWR's contact assumptions (no slip in stance, landing no
# faster than 1.5 m/s) and the variational integrator (59.5). No contact schedule is given
# (TOWR's first schedule for this task, 0.6/0.4/0.5 s, ends in restoration failure). dt 0.02 s,
# as hopper_hop_towr.yaml. final.standing and final.hold: at rest means standing on the block,
# still for the last 0.1 s (without standing the relax plan ended at the apex of a last jump,
# 17 cm above it; without the hold it reached its final pose by a 0.06 s hop landing 2 knots
# before the end, which MuJoCo does not follow). relax, fb and alm pass the referee (test
# referee/EveryExampleAndStrategy; BENCHMARKS.md).
model: planar_hopper
horizon: {steps: 100, dt: 0.02, integrator: variational_midpoint}
terrain:
  edge_radius: 0.01
  boxes:
    - {x_min: 0.6, x_max: 3.0, height: 0.5}
friction: {mu: 0.8, model: cone}
contact: {slip: none, max_touchdown_speed: 1.5}
initial:
  q: [0.0, 0.55, 0.0, 0.0, 0.55]
  v: [0, 0, 0, 0, 0]
final:
  q: [1.0, null, 0.0, 0.0, 0.55]
  v: [0, 0, 0, 0, 0]
  standing: [true]
  hold: 0.1
  contact_x: [[0.8, 1.2]]
costs:
  effort: [1.0e-2, 1.0e-4]
  force_rate: 1.0e-2
solver: {strategy: relax, backend: ipopt}
