# Issue 12: l: 1.0e+29 and a point l^12 (1e348): jacobian --at gave rank 0 with nan.
# Property: a located error (too large at the file's values).
parameters: {l: 1.0e+29}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[l^12, 0], [0, 0]]}
