# A list where a joint mapping is expected.
# expect: 7:5: joints[0]: expected a mapping
# schema: rejects
links: [ground, bar]
base: ground
joints:
  - [R, bar, ground]
