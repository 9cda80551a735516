# Issue 12: positive: !!bool maybe. Property: a located error, no crash.
parameters: {l: {value: 1, positive: !!bool maybe}}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[l, 0], [0, 0]]}
