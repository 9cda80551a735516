# Degenerate: two links joined to each other but not to the base: refused (exit 2).
name: disconnected pair
links: [ground, a, b, c]
base: ground
joints:
  - {type: R, links: [a, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [b, c], points: [[0, 0], [1, 0]]}
