# Issue 12: value: !!int "abc", a tagged scalar its tag cannot construct. Property: a
# located error, no crash.
parameters: {l: {value: !!int "abc"}}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[l, 0], [0, 0]]}
