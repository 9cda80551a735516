# YAML merge keys are not part of the format.
# expect: 10:5: joints[1].type: missing key 'type'
# expect: 10:5: joints[1].links: missing key 'links'
# expect: 10:6: joints[1]: merge keys ('<<') are not supported
# schema: inexpressible
links: [ground, bar]
base: ground
joints:
  - &pin {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}
  - {<<: *pin, points: [[1, 0], [1, 0]]}
