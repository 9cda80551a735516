# Issue 12: a parameter named mu_1: it collided with kcm's own force unknowns.
# Property: a located error (reserved name).
parameters: {mu_1: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[mu_1, 0], [0, 0]]}
