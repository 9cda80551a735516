# Parameter names that clash with built-in and pose symbol names.
# expect: 6:3: parameters.pi: reserved name 'pi'
# expect: 7:3: parameters.theta_bar: reserved name 'theta_bar' (kcm's own symbols start with theta_)
# schema: rejects
parameters:
  pi: 3.0
  theta_bar: 1.0
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[0, 0], [0, 0]]}
