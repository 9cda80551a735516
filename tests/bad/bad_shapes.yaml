# Points of the wrong shape, a missing key in a joint.
# expect: 9:45: joints[0].points: expected 2 items, got 1
# expect: 10:5: joints[1].links: missing key 'links'
# expect: 10:32: joints[1].points[1]: expected 2 items, got 3
# schema: rejects
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0]]}
  - {type: R, points: [[0, 0], [0, 0, 0]]}
