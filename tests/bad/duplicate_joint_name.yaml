# Two joints with the same explicit name.
# expect: 8:12: joints[1].name: duplicate name 'J0'
# schema: inexpressible
links: [ground, link1, link2]
base: ground
joints:
  - {name: J0, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {name: J0, type: R, links: [link2, link1], points: [[0, 0], [1, 0]]}
