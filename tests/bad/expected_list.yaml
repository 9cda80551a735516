# A mapping where a list is expected.
# expect: 4:8: links: expected a list
# schema: rejects
links: {ground: 1, bar: 2}
base: ground
joints: []
