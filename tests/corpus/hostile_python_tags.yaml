# Hostile: PyYAML's unsafe tags: with yaml.load (not safe_load) these would run code.
name: !!python/object/apply:os.system ["touch pwned"]
parameters:
  l1: !!python/object/apply:subprocess.check_output [["touch", "pwned"]]
  l2: !!python/name:os.system
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[!!python/object/new:os.system ["touch pwned"], 0], [0, 0]]}
