# Expressions outside the grammar or its bounds.
# expect: 11:47: joints[0].points[0][0]: invalid expression 'a^17': exponent 17 is too large (at most 16 and simple fractions)
# expect: 11:55: joints[0].points[0][1]: invalid expression 'a.real': attribute access is not allowed
# expect: 11:67: joints[0].points[1][0]: invalid expression 'sin(a, a)': sin() takes exactly one argument
# expect: 11:80: joints[0].points[1][1]: invalid expression '1 +': syntax error: invalid syntax
# schema: rejects
parameters: {a: 1.0}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [["a^17", "a.real"], ["sin(a, a)", "1 +"]]}
