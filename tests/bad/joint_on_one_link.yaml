# A joint whose plus and minus links are the same.
# expect: 8:22: joints[1].links: joint on one link 'link1'
# schema: rejects
links: [ground, link1]
base: ground
joints:
  - {type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [link1, link1], points: [[0, 0], [1, 0]]}
