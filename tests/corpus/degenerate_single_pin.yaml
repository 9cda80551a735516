# Degenerate: one link pinned to the base: no loop, mu = 1, never singular; the reduction
# eliminates every equation (an empty reduced Jacobian).
name: single pin
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[1, 0], [0, 0]]}
