# Held-apart hard problems for the warm-start benchmark: between the points of
# hopper_platform_library_high.yaml (platforms 1.05-1.35 m, jumps 1.45-1.85 m), where cold
# starts begin to fail. Not in the library.
base: hopper_platform_base.yaml
name: hopper_platform_hard
sample: {count: 8, seed: 7}
parameters:
  - name: height
    set: {"terrain.boxes[0].height": 0}
    range: [1.05, 1.35]
  - name: distance
    set: {"final.q[0]": 0, "final.contact_x[0][0]": -0.2, "final.contact_x[0][1]": 0.2}
    range: [1.45, 1.85]
