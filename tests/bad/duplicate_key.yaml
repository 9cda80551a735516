# A key repeated in one mapping.
# expect: 10:5: joints[0].type: duplicate key 'type'
# schema: rejects
links: [ground, bar]
base: ground
joints:
  - type: R
    links: [bar, ground]
    points: [[0, 0], [0, 0]]
    type: P
