# TOWR's ANYmal flat task: walk 1 m forward in 2.4 s on flat ground, from standing to standing,
# as a single rigid body with four massless feet (59.6; docs/quadruped.md). No gait is given:
# each foot's contact is a complementarity pair per step, and the optimizer decides which feet
# lift and when (the gaits found are short bounds, not trots; BENCHMARKS.md "Quadruped").
# The parameters are ANYmal-like (29.5 kg, TOWR's inertia, nominal feet at (+-0.34, +-0.19,
# -0.42) m in the base frame, kinematic boxes of +-(0.15, 0.1, 0.1) m); they are the defaults
# and are written out here to show the fields.
model: quadruped
parameters:
  mass: 29.5
  inertia: [0.946438, 1.94478, 2.01835, 0.000938112, -0.00595386, -0.00146328]  # Ixx Iyy Izz Ixy Ixz Iyz
  nominal_feet: [[0.34, 0.19, -0.42], [0.34, -0.19, -0.42], [-0.34, 0.19, -0.42], [-0.34, -0.19, -0.42]]
  max_deviation: [0.15, 0.1, 0.1]
  foot_mass: 0.25   # only the MuJoCo counterpart's legs carry it
horizon: {steps: 48, dt: 0.05}
friction: {mu: 0.8, model: cone}
contact: {max_touchdown_speed: 1.0, swing_clearance: 0.03, max_foot_speed: 3.0}
initial:
  base: [0.0, 0.0, 0.45]
  rotation: [0.0, 0.0, 0.0]   # feet under their nominal positions, on the ground
final:
  base: [1.0, 0.0, 0.45]
  rotation: [0.0, 0.0, 0.0]
solver: {strategy: alm, backend: ipopt}
