# Hostile: code in coordinates; every one must be refused, none run (no file appears).
parameters: {l1: 1, l2: 2}
links: [ground, a, b, c, d]
base: ground
joints:
  - {type: R, links: [a, ground], points: [["__import__('os').system('touch pwned')", 0], [0, 0]]}
  - {type: R, links: [b, ground], points: [["open('pwned', 'w').write('x')", 0], [0, 0]]}
  - {type: R, links: [c, ground], points: [["exec('import os; os.system(\"touch pwned\")')", 0], [0, 0]]}
  - {type: R, links: [d, ground], points: [["(lambda: l1)()", "l1.__class__.__bases__"], ["sympy.sympify('1')", "eval('1')"]]}
