# Degenerate: two non-parallel P joints between the same links: nothing can move, and the
# direction equations contradict each other (no configuration at all).
name: crossed slides
links: [ground, slider]
base: ground
joints:
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 0]], directions: [[1, 0], [1, 0]]}
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 0]], directions: [[0, 1], [1, 0]]}
