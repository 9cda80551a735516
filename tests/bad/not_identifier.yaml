# A link name that is not an identifier.
# expect: 5:17: links[1]: not an identifier: '1abc'
# expect: 8:23: joints[0].links: unknown link '1abc'
# schema: rejects
links: [ground, 1abc]
base: ground
joints:
  - {type: R, links: [1abc, ground], points: [[0, 0], [0, 0]]}
