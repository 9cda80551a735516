# The base is not one of the links.
# expect: 5:7: base: unknown link 'foo'
# schema: inexpressible
links: [ground, bar]
base: foo
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}
