# A parameter mapping with a key that is not value/positive/nonzero/angle.
# expect: 5:20: parameters.d0.foo: unknown key 'foo'
# schema: rejects
parameters:
  d0: {value: 1.0, foo: true}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [d0, 0]]}
