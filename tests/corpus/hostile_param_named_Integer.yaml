# Issue 12: a parameter named Integer: factors could not be read back with sympify(s, locals=names).
# Property: a located error (reserved name).
parameters: {Integer: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[Integer, 0], [0, 0]]}
