# Infinity is not a coordinate, NaN not a value.
# expect: 6:15: parameters.d0.value: not a finite number: '.nan'
# expect: 10:47: joints[0].points[0][0]: not a finite number: '.inf'
# schema: inexpressible
parameters:
  d0: {value: .nan}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[.inf, 0], [d0, 0]]}
