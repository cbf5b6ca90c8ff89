# Second library family: higher platforms and longer jumps (1.1 / 1.3 m x 1.5 / 1.8 m), the
# region where cold starts begin to fail with the current core (measured 2026-12-13:
# 1.1 m x 1.8 m ends "infeasible" from the cold guess). Built into the same library file:
#   footfall-library build --family examples/families/hopper_platform_library_high.yaml --library hopper.ffl
base: hopper_platform_base.yaml
name: hopper_platform_library_high
grid:
  - name: height
    set: {"terrain.boxes[0].height": 0}
    values: [1.1, 1.3]
  - name: distance
    set: {"final.q[0]": 0, "final.contact_x[0][0]": -0.2, "final.contact_x[0][1]": 0.2}
    values: [1.5, 1.8]
