# Catalogue copy of tests/literature/3prr.yaml (its facts and oracle checks are there).
# 3-PRR planar parallel manipulator: each leg a slider on a guide of the ground (P), a rod
# (R at the slider, R at the platform).
# Sources: J.-P. Merlet, "Parallel Robots", 2nd ed., Springer 2006, ch. 2 (the planar
# 3-PRR among the 3-dof planar parallel robots) and ch. 6 (its singularities: each rod
# perpendicular to its guide, i.e. at the extreme of its reach, with the three rod lines
# concurrent); C. M. Gosselin and J. Angeles 1990 (closed-loop singularities);
# I. A. Bonev, D. Zlatanov, C. M. Gosselin, "Singularity analysis of 3-DOF planar
# parallel mechanisms via screw theory", J. Mech. Design 125, 2003.
#
# Parameters:
#   guide i (i = 1, 2, 3): the line through Gi with direction (cos nu_i, sin nu_i) in the
#       ground, G1 = (0, 0), G2 = (g2x, 0), G3 = (g3x, g3y); nu_i angles.
#   slider i (link i) slides on guide i (P joint Ji: the slider's x axis on the guide);
#   rod i (link i+3) turns about the slider's origin (R joint J(i+3)), length li, and
#       carries the platform joint J(i+6) at its end (li, 0).
#   platform anchors in link7's frame P1 = (0, 0), P2 = (a2x, 0), P3 = (a3x, a3y).
# A leg is at its extreme when its rod is perpendicular to its guide (the platform anchor
# at distance li from the guide line).
# Values: a REGULAR design that assembles (tests/oracle).
name: 3-PRR
description: 3-PRR planar parallel manipulator (prismatic joints on the ground).
parameters:
  g2x: {positive: true, value: 4.73}
  g3x: {value: 1.63}
  g3y: {positive: true, value: 2.46}
  nu1: {angle: true, value: 0.32}
  nu2: {angle: true, value: 2.61}
  nu3: {angle: true, value: -0.79}
  l1: {positive: true, value: 1.27}
  l2: {positive: true, value: 1.39}
  l3: {positive: true, value: 1.44}
  a2x: {positive: true, value: 0.94}
  a3x: {value: 0.48}
  a3y: {positive: true, value: 0.96}
links: [ground, link1, link2, link3, link4, link5, link6, link7]
base: ground
joints:
  - {name: J1, type: P, links: [link1, ground], points: [[0, 0], [0, 0]],
     directions: [[1, 0], ["cos(nu1)", "sin(nu1)"]]}
  - {name: J2, type: P, links: [link2, ground], points: [[0, 0], [g2x, 0]],
     directions: [[1, 0], ["cos(nu2)", "sin(nu2)"]]}
  - {name: J3, type: P, links: [link3, ground], points: [[0, 0], [g3x, g3y]],
     directions: [[1, 0], ["cos(nu3)", "sin(nu3)"]]}
  - {name: J4, type: R, links: [link4, link1], points: [[0, 0], [0, 0]]}
  - {name: J5, type: R, links: [link5, link2], points: [[0, 0], [0, 0]]}
  - {name: J6, type: R, links: [link6, link3], points: [[0, 0], [0, 0]]}
  - {name: J7, type: R, links: [link4, link7], points: [[l1, 0], [0, 0]]}
  - {name: J8, type: R, links: [link5, link7], points: [[l2, 0], [a2x, 0]]}
  - {name: J9, type: R, links: [link6, link7], points: [[l3, 0], [a3x, a3y]]}
