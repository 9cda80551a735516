# Degenerate: a four-bar whose ground link is a parameter with the value 0 (not declared
# positive): both ground pivots coincide.
name: coincident ground pivots
parameters:
  l1: {positive: true, value: 1.0}
  l2: {positive: true, value: 2.0}
  l3: {positive: true, value: 1.5}
  l4: {value: 0}
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [l1, 0]]}
  - {type: R, links: [rocker, coupler], points: [[l3, 0], [l2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [l4, 0]]}
