# Hostile: YAML 1.1 surprises: yes/no/on/off are booleans, 1:30 is sexagesimal, 0o17 octal.
parameters:
  a: {value: 1:30}
  b: {value: 0o17}
  c: {positive: yes, value: 2}
links: [ground, yes, no, on, off, ~]
base: ground
joints:
  - {type: R, links: [yes, ground], points: [[1_000, 0x10], [0, 0]]}
