# A value against its own assumption.
# expect: 5:30: parameters.d0.value: value 0.0 violates nonzero: true
# schema: rejects
parameters:
  d0: {nonzero: true, value: 0.0}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [d0, 0]]}
