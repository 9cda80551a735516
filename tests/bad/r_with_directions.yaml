# An R joint has no slide directions.
# expect: 8:6: joints[0].directions: unexpected key 'directions' for an R joint
# schema: rejects
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]],
     directions: [[1, 0], [1, 0]]}
