# A slide direction that is zero once parsed.
# expect: 9:19: joints[0].directions[0]: zero slide direction
# schema: inexpressible
parameters: {a: 1.0}
links: [ground, slider]
base: ground
joints:
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 0]],
     directions: [[a - a, 0], [1, 0]]}
