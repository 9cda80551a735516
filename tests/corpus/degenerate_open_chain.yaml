# Degenerate: an open 3R arm with a P at its end: no loop, mu = 4, never singular.
name: open chain
parameters:
  l1: {positive: true, value: 1}
links: [ground, a, b, c, d]
base: ground
joints:
  - {type: R, links: [a, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [b, a], points: [[0, 0], [l1, 0]]}
  - {type: R, links: [c, b], points: [[0, 0], [l1, 0]]}
  - {type: P, links: [d, c], points: [[0, 0], [0, 0]], directions: [[1, 0], [1, 0]]}
