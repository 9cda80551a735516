# A value against its own assumption.
# expect: 5:31: parameters.d0.value: value -1 violates positive: true
# schema: rejects
parameters:
  d0: {positive: true, value: -1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [d0, 0]]}
