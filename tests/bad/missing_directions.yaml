# A P joint needs directions.
# expect: 7:5: joints[0].directions: missing key 'directions'
# schema: rejects
links: [ground, slider]
base: ground
joints:
  - {type: P, links: [slider, ground], points: [[0, 0], [0, 0]]}
