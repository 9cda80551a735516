# Degenerate: a parallelogram four-bar with numeric equal opposite lengths (1, 2, 1, 2):
# l1 - l2 + l3 - l4 = 0 identically, so the design is singular (the change point).
name: numeric parallelogram
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [1, 0]]}
  - {type: R, links: [rocker, coupler], points: [[1, 0], [2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [2, 0]]}
