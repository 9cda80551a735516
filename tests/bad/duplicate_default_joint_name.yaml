# The second joint's default name J1 is already taken by the first joint.
# expect: 8:5: joints[1]: duplicate name 'J1'
# schema: inexpressible
links: [ground, link1, link2]
base: ground
joints:
  - {name: J1, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [link2, link1], points: [[0, 0], [1, 0]]}
