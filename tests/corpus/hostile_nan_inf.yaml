# Hostile: NaN and infinities as values and coordinates.
parameters:
  l1: {positive: true, value: .nan}
  l2: .inf
  l3: {value: -.Inf}
  l4: {value: 1e400}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[.NaN, -.inf], [1e999, 0]]}
