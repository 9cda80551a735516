# Hostile: merge keys and anchors reused across joints (aliases are fine, '<<' is not).
parameters: {l1: {positive: true, value: 1.0}}
links: [ground, a, b]
base: ground
joints:
  - &j {type: R, links: [a, ground], points: &p [[l1, 0], [0, 0]]}
  - {<<: *j, links: [b, a]}
  - {type: R, links: [b, ground], points: *p}
