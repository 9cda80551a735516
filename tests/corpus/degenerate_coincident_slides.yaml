# Degenerate: two P joints on the same line between the same links.
name: two slides on one line
parameters:
  a: {value: 0.5}
links: [ground, slider]
base: ground
joints:
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 0]], directions: [[1, 0], [1, 0]]}
  - {type: P, links: [slider, ground], points: [[a, 0], [a, 0]], directions: [[2, 0], [-1, 0]]}
