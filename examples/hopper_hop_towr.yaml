# TOWR's monoped task with TOWR's contact assumptions: hop 1 m forward on flat ground in 2 s,
# from rest to rest, the foot not sliding while it carries an impulse (TOWR's stance) and
# landing no faster than 1.5 m/s; the variational integrator (59.5). Unlike TOWR no contact
# schedule is given. final.standing and final.hold: at rest means standing on the ground, still
# for the last 0.1 s (without the hold the plan could reach its final pose by a last small hop).
# A foot moving along the ground keeps 3 cm above it (swing_clearance): without it the plans
# tapped the ground for a step in mid-flight or bounced after landing, and MuJoCo's hopper, a
# few millimetres off the plan, missed the tap or bounced differently (fb, alm: tracking 6-9 cm).
# dt 0.02 s: MuJoCo follows each step within half a centimetre (at 0.05 s: 8-23 cm). relax, fb
# and alm pass the referee (test referee/EveryExampleAndStrategy; BENCHMARKS.md).
model: planar_hopper
horizon: {steps: 100, dt: 0.02, integrator: variational_midpoint}
friction: {mu: 0.8, model: cone}
contact: {slip: none, max_touchdown_speed: 1.5, swing_clearance: 0.03}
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
solver: {strategy: relax, backend: ipopt}
