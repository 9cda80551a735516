# An assumption must be true or false.
# expect: 5:18: parameters.d0.positive: expected a boolean (true or false)
# schema: rejects
parameters:
  d0: {positive: 1, value: 1.0}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [d0, 0]]}
