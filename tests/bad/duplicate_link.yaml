# The same link name twice.
# expect: 4:24: links[2]: duplicate name 'link1'
# schema: rejects
links: [ground, link1, link1]
base: ground
joints:
  - {type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
