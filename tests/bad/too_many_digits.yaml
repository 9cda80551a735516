# Numbers longer than any design needs.
# expect: 7:47: joints[0].points[0][0]: number has more than 30 digits
# schema: inexpressible
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[1234567890123456789012345678901, 0], [0, 0]]}
