# A YAML tag that a safe loader does not know.
# expect: 4:8: links: unsupported tag '!!python/object:os.system'
# schema: unloadable
links: !!python/object:os.system [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}
