# Hostile: joints whose fields have the wrong types.
parameters: {l1: 1}
links: [ground, a, b, c]
base: ground
joints:
  - "R"
  - {type: [R], links: "a ground", points: 0}
  - {type: R, links: [b, ground], points: [[0, 0, 0], [0]]}
  - {type: P, links: [c, ground], points: [[0, 0], [0, 0]], directions: [[0, 0], ["0*l1", "l1-l1"]]}
  - {type: 7, links: [[c], {a: 1}], points: [[true, null], [~, 2001-12-14]]}
