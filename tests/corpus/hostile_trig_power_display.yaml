# Issue 12: a joint at (cos(a)+sin(b)+cos(c)+sin(d))^10: display trigsimp ran 150 s.
# Property: refused (too many terms once multiplied out), located.
parameters: {a: 1, b: 1, c: 1, d: 1, e: 1, f: 1, g: 1, h: 1, n: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [['(cos(a)+sin(b)+cos(c)+sin(d))^10', 0], [0, 0]]}
