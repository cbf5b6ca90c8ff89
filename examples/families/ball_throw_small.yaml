# A tiny family for tests and demos: the ball of examples/ball_throw.yaml thrown 1.6-2.0 m
# (each solve takes about 0.3-1 s).
base: ../ball_throw.yaml
name: ball_throw_small
grid:
  - name: distance
    set: {"final.q[0]": 0}
    values: [1.6, 2.0]
