# A joint on a link that is not declared.
# expect: 9:23: joints[2].links: unknown link 'leg9'
# schema: inexpressible
links: [ground, link1, link2]
base: ground
joints:
  - {type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [link2, link1], points: [[0, 0], [1, 0]]}
  - {type: R, links: [leg9, link2], points: [[0, 0], [1, 0]]}
