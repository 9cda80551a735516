# Code in a coordinate: parsed and refused, never run.
# expect: 7:55: joints[0].points[1][0]: invalid expression '__import__('os').system('touch x')': calls to '__import__' are not allowed
# schema: rejects
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], ["__import__('os').system('touch x')", 0]]}
