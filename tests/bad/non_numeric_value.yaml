# A parameter value that is not a number.
# expect: 5:31: parameters.d0.value: non-numeric value 'abc'
# schema: rejects
parameters:
  d0: {positive: true, value: abc}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [d0, 0]]}
