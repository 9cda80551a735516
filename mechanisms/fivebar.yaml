# The planar five-bar (5R) linkage, a closed chain with two degrees of freedom (e.g. the
# five-bar parallel manipulator): ground pivots at (0, 0) and (l5, 0), chain
# ground - link1 - link2 - link3 - link4 - ground with lengths l1 .. l4.
name: five-bar linkage
description: Planar 5R closed chain, two degrees of freedom.
parameters:
  l1: {positive: true, value: 1.0}
  l2: {positive: true, value: 2.0}
  l3: {positive: true, value: 2.0}
  l4: {positive: true, value: 1.0}
  l5: {positive: true, value: 1.5}   # ground link
links: [ground, link1, link2, link3, link4]
base: ground
joints:
  - {type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [link2, link1], points: [[0, 0], [l1, 0]]}
  - {type: R, links: [link3, link2], points: [[0, 0], [l2, 0]]}
  - {type: R, links: [link4, link3], points: [[0, 0], [l3, 0]]}
  - {type: R, links: [link4, ground], points: [[l4, 0], [l5, 0]]}
