# Booleans and lists are not coordinates.
# expect: 8:47: joints[0].points[0][0]: expected a number or an expression
# expect: 8:58: joints[0].points[1][0]: expected a number or an expression
# schema: rejects
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[true, 0], [[0], 0]]}
