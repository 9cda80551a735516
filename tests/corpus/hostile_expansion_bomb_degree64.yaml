# Issue 12: ((a+...+h)^4)^16, degree 64 within every stated bound, 200 bytes: 10^9
# terms once multiplied out. Property: refused at once, located.
parameters: {a: 1, b: 1, c: 1, d: 1, e: 1, f: 1, g: 1, h: 1, n: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [['((a+b+c+d+e+f+g+h)^4)^16', 0], [0, 0]]}
