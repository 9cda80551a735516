# Hostile: duplicate keys at every level (YAML says they are an error).
links: [ground, bar]
links: [ground, other]
base: ground
base: bar
parameters: {a: 1, a: 2}
joints:
  - {type: R, type: P, links: [bar, ground], points: [[0, 0], [0, 0]], points: [[1, 1], [1, 1]]}
