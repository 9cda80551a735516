# General 3-RPR planar parallel manipulator (R-P-R legs) with general base and platform
# triangles given by anchor coordinates, and the paper's slide offsets d1..d6.
# Sources: the paper (Sec. 5, Fig. 3, Eqs. 15-16), whose base and platform are given by
# lengths and angles (mechanisms/3rpr.yaml); C. M. Gosselin and J. Angeles 1990 (IEEE
# Trans. Robotics and Automation 6(3)); J.-P. Merlet, "Parallel Robots", 2nd ed., 2006,
# ch. 3 (direct kinematics of the 3-RPR: a polynomial of degree 6) and ch. 6.
#
# Parameters:
#   base anchors B1 = (0, 0), B2 = (b2x, 0), B3 = (b3x, b3y)     (a general triangle)
#   platform anchors in link7's frame P1 = (0, 0), P2 = (a2x, 0), P3 = (a3x, a3y)
#   leg i = 1, 2, 3: link i turns about Bi (R joint Ji) and carries the slide line
#       y = di of its own frame; link i+3 slides on it (P joint J(i+3)) and carries the
#       platform joint J(i+6) at distance d(i+3) from the slide line. Offsets are signed
#       lengths (no assumption); at a leg's extreme |Bi Pi| = |di - d(i+3)| or
#       |di + d(i+3)| (the two branches of the slide angle).
# Joint numbers follow mechanisms/3rpr.yaml.
# Values: a REGULAR design (tests/oracle).
name: 3-RPR general
description: 3-RPR planar parallel manipulator, general triangles by coordinates, slide offsets.
parameters:
  b2x: {positive: true, value: 3.68}
  b3x: {value: 1.4}
  b3y: {positive: true, value: 3.28}
  a2x: {positive: true, value: 1.53}
  a3x: {value: 0.48}
  a3y: {positive: true, value: 0.94}
  d1: {value: 0.89}
  d2: {value: 0.76}
  d3: {value: 1.08}
  d4: {value: 0.71}
  d5: {value: 0.5}
  d6: {value: 0.66}
links: [ground, link1, link2, link3, link4, link5, link6, link7]
base: ground
joints:
  - {name: J1, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {name: J2, type: R, links: [link2, ground], points: [[0, 0], [b2x, 0]]}
  - {name: J3, type: R, links: [link3, ground], points: [[0, 0], [b3x, b3y]]}
  - {name: J4, type: P, links: [link4, link1], points: [[0, 0], [0, d1]],
     directions: [[1, 0], [1, 0]]}
  - {name: J5, type: P, links: [link5, link2], points: [[0, 0], [0, d2]],
     directions: [[1, 0], [1, 0]]}
  - {name: J6, type: P, links: [link6, link3], points: [[0, 0], [0, d3]],
     directions: [[1, 0], [1, 0]]}
  - {name: J7, type: R, links: [link4, link7], points: [[0, d4], [0, 0]]}
  - {name: J8, type: R, links: [link5, link7], points: [[0, d5], [a2x, 0]]}
  - {name: J9, type: R, links: [link6, link7], points: [[0, d6], [a3x, a3y]]}
