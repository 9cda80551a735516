# General 3-RRR planar parallel manipulator: base and platform triangles fully free.
# Sources: C. M. Gosselin and J. Angeles, "Singularity analysis of closed-loop kinematic
# chains", IEEE Trans. Robotics and Automation 6(3), 1990 (the planar 3-RRR);
# J.-P. Merlet, "Parallel Robots", 2nd ed., Springer 2006, ch. 2 and 6 (3-RRR, singular
# configurations: the three leg lines concurrent); the paper's ref. [1] (Cocke, Donelan,
# Gibson: KCM of the 3-RRR).
#
# Parameters (no special values: triangles general, legs all different):
#   base anchors B1 = (0, 0), B2 = (b2x, 0), B3 = (b3x, b3y)     (a general triangle; the
#       frame is chosen with B1 at the origin and B2 on the x axis, no loss of generality)
#   platform anchors, in the platform frame link7: P1 = (0, 0), P2 = (a2x, 0),
#       P3 = (a3x, a3y)                                          (likewise general)
#   leg i = 1, 2, 3: link i of length li (base side, R joint Ji at Bi), link i+3 of length
#       l(i+3) (platform side); R joint J(i+3) between them, J(i+6) at Pi.
# Joint numbers follow mechanisms/3rrr.yaml and the paper's 3-RPR.
# Values: a REGULAR design (tests/oracle): no two-leg loop flattened, no all-legs
# double assembly near it.
name: 3-RRR general
description: 3-RRR planar parallel manipulator with general base and platform triangles.
parameters:
  b2x: {positive: true, value: 3.74}
  b3x: {value: 1.86}
  b3y: {positive: true, value: 3.1}
  a2x: {positive: true, value: 1.47}
  a3x: {value: 0.42}
  a3y: {positive: true, value: 1.24}
  l1: {positive: true, value: 1.77}
  l2: {positive: true, value: 1.45}
  l3: {positive: true, value: 2.06}
  l4: {positive: true, value: 1.66}
  l5: {positive: true, value: 1.4}
  l6: {positive: true, value: 2.28}
links: [ground, link1, link2, link3, link4, link5, link6, link7]
base: ground
joints:
  - {name: J1, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {name: J2, type: R, links: [link2, ground], points: [[0, 0], [b2x, 0]]}
  - {name: J3, type: R, links: [link3, ground], points: [[0, 0], [b3x, b3y]]}
  - {name: J4, type: R, links: [link4, link1], points: [[0, 0], [l1, 0]]}
  - {name: J5, type: R, links: [link5, link2], points: [[0, 0], [l2, 0]]}
  - {name: J6, type: R, links: [link6, link3], points: [[0, 0], [l3, 0]]}
  - {name: J7, type: R, links: [link4, link7], points: [[l4, 0], [0, 0]]}
  - {name: J8, type: R, links: [link5, link7], points: [[l5, 0], [a2x, 0]]}
  - {name: J9, type: R, links: [link6, link7], points: [[l6, 0], [a3x, a3y]]}
