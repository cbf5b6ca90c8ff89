# Held-apart test family for the warm-start benchmark: problems that are not in the library
# (random heights and distances between its grid points), the upper part of the range being
# where cold starts fail. Same base and parameter paths as hopper_platform_library.yaml.
base: hopper_platform_base.yaml
name: hopper_platform_heldout
sample: {count: 8, seed: 3}
parameters:
  - name: height
    set: {"terrain.boxes[0].height": 0}
    range: [0.25, 0.95]
  - name: distance
    set: {"final.q[0]": 0, "final.contact_x[0][0]": -0.2, "final.contact_x[0][1]": 0.2}
    range: [0.95, 1.3]
