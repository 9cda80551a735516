# Degenerate: a four-bar that cannot be assembled (1 + 1 + 1 < 10): empty C-space.
name: unassemblable four-bar
parameters:
  l1: {positive: true, value: 1.0}
  l2: {positive: true, value: 1.0}
  l3: {positive: true, value: 1.0}
  l4: {positive: true, value: 10.0}
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [l1, 0]]}
  - {type: R, links: [rocker, coupler], points: [[l3, 0], [l2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [l4, 0]]}
