# An expression with a name that is not a declared parameter.
# expect: 9:48: joints[1].points[0][0]: undeclared symbol 'q'
# schema: inexpressible
parameters: {l1: 1.0}
links: [ground, link1, link2]
base: ground
joints:
  - {type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [link2, link1], points: [[q, 0], [l1, 0]]}
