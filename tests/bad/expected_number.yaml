# A list where a parameter value is expected.
# expect: 5:15: parameters.d0.value: expected a number
# schema: rejects
parameters:
  d0: {value: [1, 2]}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [d0, 0]]}
