# Issue 12: a parameter named Abs: factors could not be read back with sympify(s, locals=names).
# Property: a located error (reserved name).
parameters: {Abs: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[Abs, 0], [0, 0]]}
