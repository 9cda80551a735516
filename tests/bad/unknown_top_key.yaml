# A top-level key that FORMAT.md does not define.
# expect: 6:1: foo: unknown key 'foo'
# schema: rejects
links: [ground, bar]
base: ground
foo: 1
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}
