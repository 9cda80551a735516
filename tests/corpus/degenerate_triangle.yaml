# Degenerate: a triangle of three links and three R joints is a structure (k = 2, t = 3,
# mu = 0). Singular only when flattened: a ± b ± 1 = 0.
name: triangle structure
parameters:
  a: {positive: true, value: 1.0}
  b: {positive: true, value: 1.5}
links: [ground, l1, l2]
base: ground
joints:
  - {type: R, links: [l1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [l2, l1], points: [[0, 0], [a, 0]]}
  - {type: R, links: [l2, ground], points: [[b, 0], [1, 0]]}
