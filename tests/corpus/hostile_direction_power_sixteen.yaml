# Issue 12: a slide direction (a+b+c+n)^16: its length multiplied out was an endless
# expand. Property: refused, located.
parameters: {a: 1, b: 1, c: 1, d: 1, e: 1, f: 1, g: 1, h: 1, n: 1}
links: [ground, block]
base: ground
joints:
  - {type: P, links: [block, ground], points: [[0, 0], [0, e]], directions: [['(a+b+c+n)^16', 0], [1, 0]]}
