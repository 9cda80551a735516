# Issue 12: value: !!float "", a tagged scalar its tag cannot construct. Property: a
# located error, no crash.
parameters: {l: {value: !!float ""}}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[l, 0], [0, 0]]}
