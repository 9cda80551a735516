# The RRRP linkage of the paper (Sec. 4), with the frames of its Fig. 2.
# Source: the example of kcm's file format (FORMAT.md); its KCM is Eq. (11). The value of
# d3 is 0.25, not the example's 0.5: with d0 = 1, l1 = 2, l2 = 1.5, d3 = 0.5 the design lies
# on d0 - l1 + l2 - d3 = 0 (Eq. 14), and the catalogue's design should be a regular one.
name: RRRP linkage
description: Closed 4-bar with three revolute joints and one prismatic joint.
parameters:                       # the design parameters δ, in this order
  d0: {positive: true, value: 1.0}
  l1: {positive: true, value: 2.0}
  l2: {positive: true, value: 1.5}
  d3: {positive: true, value: 0.25}
links: [ground, link1, link2, link3]
base: ground                      # the link that carries the reference frame R
joints:
  - {name: J0, type: R, links: [ground, link1], points: [[0, d0], [0, 0]]}
  - {type: R, links: [link1, link2], points: [[l1, 0], [0, 0]]}
  - {type: R, links: [link2, link3], points: [[l2, 0], [0, 0]]}
  - {type: P, links: [ground, link3], points: [[0, 0], [0, -d3]],
     directions: [[1, 0], [1, 0]]}
