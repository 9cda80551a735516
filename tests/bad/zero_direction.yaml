# A slide direction that is the zero vector.
# expect: 8:27: joints[0].directions[1]: zero slide direction
# schema: rejects
links: [ground, slider]
base: ground
joints:
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 0]],
     directions: [[1, 0], [0, 0]]}
