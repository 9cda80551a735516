# Degenerate: an all-P loop: the three angle equations are dependent, so JF is singular
# in every configuration of every design (a couple loads the loop).
name: PPP loop
links: [ground, s1, s2]
base: ground
joints:
  - {type: P, links: [s1, ground], points: [[0, 0], [0, 0]], directions: [[1, 0], [1, 0]]}
  - {type: P, links: [s2, s1], points: [[0, 0], [0, 0]], directions: [[0, 1], [0, 1]]}
  - {type: P, links: [s2, ground], points: [[0, 0], [0, 0]], directions: [[1, 1], [1, 1]]}
