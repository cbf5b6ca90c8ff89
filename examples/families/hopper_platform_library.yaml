# The trajectory library's family: the hopper jumping onto platforms 0.2-0.95 m high,
# landing 0.9-1.3 m ahead (foot within +-0.2 m of the goal). 6 x 3 = 18 problems.
# The upper rows (0.8 m, 0.95 m, and 1.3 m jumps) are where cold starts begin to fail
# (measured: 0.8 m x 1.0 m and 1.0 m x 1.3 m end in max_iter).
# Build: footfall-library build --family examples/families/hopper_platform_library.yaml --library hopper.ffl
base: hopper_platform_base.yaml
name: hopper_platform_library
grid:
  - name: height
    set: {"terrain.boxes[0].height": 0}
    values: [0.2, 0.35, 0.5, 0.65, 0.8, 0.95]
  - name: distance
    set: {"final.q[0]": 0, "final.contact_x[0][0]": -0.2, "final.contact_x[0][1]": 0.2}
    values: [0.9, 1.1, 1.3]
