# The classical planar four-bar (4R) linkage, e.g. Norton, "Design of Machinery", ch. 2:
# ground pivots at (0, 0) and (l4, 0), crank l1, coupler l2, rocker l3. The values are a
# Grashof crank-rocker: shortest + longest = 1 + 3.5 < 2.5 + 3, the shortest link the crank.
name: four-bar linkage
description: Planar 4R linkage (Grashof crank-rocker by value).
parameters:
  l1: {positive: true, value: 1.0}   # crank
  l2: {positive: true, value: 3.5}   # coupler
  l3: {positive: true, value: 2.5}   # rocker
  l4: {positive: true, value: 3.0}   # ground link
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [l1, 0]]}
  - {type: R, links: [rocker, coupler], points: [[l3, 0], [l2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [l4, 0]]}
