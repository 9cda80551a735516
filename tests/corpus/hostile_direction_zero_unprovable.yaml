# Issue 12: a slide direction exactly zero but not provably so for sympy; it printed
# theta = nan + n*pi. Property: a located error at load time.
parameters: {e: 1}
links: [ground, block]
base: ground
joints:
  - {type: P, links: [block, ground], points: [[0, 0], [0, e]], directions: [["cos(pi/7) - cos(2*pi/7) + cos(3*pi/7) - 1/2", 0], [1, 0]]}
