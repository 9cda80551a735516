# Issue 12: a slide direction sin(sin(...20 deep...(a))): simplify(atan2(...)) was
# exponential. Property: jacobian --reduced is quick (bounded simplification).
parameters: {a: 1, e: 1}
links: [ground, block]
base: ground
joints:
  - {type: P, links: [block, ground], points: [[0, 0], [0, e]], directions: [["sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(a))))))))))))))))))))", 0], [1, 0]]}
