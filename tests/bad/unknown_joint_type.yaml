# A joint type other than R and P.
# expect: 7:12: joints[0].type: unknown joint type 'Q'
# schema: rejects
links: [ground, bar]
base: ground
joints:
  - {type: Q, links: [bar, ground], points: [[0, 0], [0, 0]]}
