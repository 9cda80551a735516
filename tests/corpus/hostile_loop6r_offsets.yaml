# Issue 12: a 6R loop with offsets [a_i, b_i] (12 parameters). Property: bounded by --timeout.
parameters: {a0: 1, b0: 1, a1: 2, b1: 1, a2: 3, b2: 1, a3: 4, b3: 1, a4: 5, b4: 1, a5: 6, b5: 1}
links: [ground, b1, b2, b3, b4, b5]
base: ground
joints:
  - {type: R, links: [b1, ground], points: [[0, 0], [a0, b0]]}
  - {type: R, links: [b2, b1], points: [[0, 0], [a1, b1]]}
  - {type: R, links: [b3, b2], points: [[0, 0], [a2, b2]]}
  - {type: R, links: [b4, b3], points: [[0, 0], [a3, b3]]}
  - {type: R, links: [b5, b4], points: [[0, 0], [a4, b4]]}
  - {type: R, links: [ground, b5], points: [[0, 0], [a5, b5]]}
