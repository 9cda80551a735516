# Degenerate: a symbolic four-bar without values: numeric commands cannot run on it.
name: four-bar without values
parameters:
  l1: {positive: true}
  l2: {positive: true}
  l3: {positive: true}
  l4: {positive: true}
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [l1, 0]]}
  - {type: R, links: [rocker, coupler], points: [[l3, 0], [l2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [l4, 0]]}
