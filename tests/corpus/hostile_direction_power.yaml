# Issue 12: a slide direction (a+b+c+n)^8 (165 terms): its length sqrt(x² + y²) has 969
# once multiplied out (the issue's (a+b+c+n)^16 hung in expand). Property: refused.
parameters: {a: 1, b: 1, c: 1, d: 1, e: 1, f: 1, g: 1, h: 1, n: 1}
links: [ground, block]
base: ground
joints:
  - {type: P, links: [block, ground], points: [[0, 0], [0, e]], directions: [['(a+b+c+n)^8', 0], [1, 0]]}
