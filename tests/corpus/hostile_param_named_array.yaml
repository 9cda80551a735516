# Issue 12: a parameter named array: it shadows numpy's array in the generated numeric code.
# Property: a located error (reserved name).
parameters: {array: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[array, 0], [0, 0]]}
