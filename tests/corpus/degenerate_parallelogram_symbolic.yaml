# Degenerate: a parallelogram family (crank a, coupler b, rocker a, ground b): every design
# of the family is singular.
name: parallelogram family
parameters:
  a: {positive: true, value: 1.0}
  b: {positive: true, value: 2.0}
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [a, 0]]}
  - {type: R, links: [rocker, coupler], points: [[a, 0], [b, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [b, 0]]}
