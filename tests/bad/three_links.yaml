# A joint on three links.
# expect: 7:22: joints[0].links: expected 2 items, got 3
# schema: rejects
links: [ground, link1, link2]
base: ground
joints:
  - {type: R, links: [link1, link2, ground], points: [[0, 0], [0, 0]]}
