# Degenerate: a four-bar braced by a diagonal bar from the ground pivot to the coupler's far
# joint: k = 4, t = 6, mu = 0, a structure.
name: four-bar with a diagonal
parameters:
  l1: {positive: true, value: 1.0}
  l2: {positive: true, value: 3.5}
  l3: {positive: true, value: 2.5}
  l4: {positive: true, value: 3.0}
  l5: {positive: true, value: 3.2}
links: [ground, crank, coupler, rocker, diag]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [l1, 0]]}
  - {type: R, links: [rocker, coupler], points: [[l3, 0], [l2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [l4, 0]]}
  - {type: R, links: [diag, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [diag, coupler], points: [[l5, 0], [l2, 0]]}
