# Issue 12: (a+b+c+d+e+f)^16: 20349 terms multiplied out. Property: refused, located.
parameters: {a: 1, b: 1, c: 1, d: 1, e: 1, f: 1, g: 1, h: 1, n: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [['(a+b+c+d+e+f)^16', 0], [0, 0]]}
