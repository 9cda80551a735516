# No base link.
# expect: 4:1: base: missing key 'base'
# schema: rejects
links: [ground, bar]
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}
