# Degenerate: two parallel P joints between the same links (a slider on two rails):
# mu = -1, and the two direction equations repeat each other (corank >= 1 everywhere).
name: slider on two parallel rails
links: [ground, slider]
base: ground
joints:
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 0]], directions: [[1, 0], [1, 0]]}
  - {type: P, links: [slider, ground], points: [[0, 1], [0, 1]], directions: [[1, 0], [1, 0]]}
