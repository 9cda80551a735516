# A parameter declared twice.
# expect: 6:3: parameters.d0: duplicate name 'd0'
# schema: inexpressible
parameters:
  d0: 1.0
  d0: 2.0
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [d0, 0]]}
