# Degenerate: a PP loop through an intermediate link (ground -P- s1 -P- ground, the two
# slides at an angle a).
name: PP loop
parameters:
  a: {angle: true, value: 0.7}
links: [ground, s1]
base: ground
joints:
  - {type: P, links: [s1, ground], points: [[0, 0], [0, 0]], directions: [[1, 0], [1, 0]]}
  - {type: P, links: [s1, ground], points: [[0, 0], [0, 1]], directions: [["cos(a)", "sin(a)"], ["cos(a)", "sin(a)"]]}
