# 3-PRP planar parallel manipulator: each leg a slider on a guide of the ground (P), a
# middle link turning on the slider (R), and a prismatic joint between the middle link and
# the platform (P).
# Sources: J.-P. Merlet, "Parallel Robots", 2nd ed., Springer 2006, ch. 2 (the 3-PRP
# among the planar 3-dof parallel robots); I. A. Bonev, D. Zlatanov, C. M. Gosselin,
# "Singularity analysis of 3-DOF planar parallel mechanisms via screw theory", J. Mech.
# Design 125, 2003 (the PRP leg transmits a force perpendicular to both slides).
#
# Parameters:
#   guide i (i = 1, 2, 3): the line through Gi with direction (cos nu_i, sin nu_i) in the
#       ground, G1 = (0, 0), G2 = (g2x, 0), G3 = (g3x, g3y); nu_i angles.
#   slider i (link i) slides on guide i (P joint Ji); link i+3 turns about the slider's
#       origin (R joint J(i+3)) and carries the slide line y = di of its own frame
#       (signed offset di, no assumption);
#   the platform (link7) slides on it (P joint J(i+6)) along its own line through Pi with
#       direction (cos mu_i, sin mu_i): P1 = (0, 0), P2 = (a2x, 0), P3 = (a3x, a3y).
# A PRP leg has three degrees of freedom, so as a passive mechanism the platform moves
# freely; a leg can carry a self-stress only when its platform line is parallel to its
# guide (see facts.py: no codimension-1 singular designs).
# Values: a REGULAR design, no platform line parallel to its guide in the design's
# reach of angles (nu_i - mu_i not near 0 mod pi).
name: 3-PRP
description: 3-PRP planar parallel manipulator (P on the ground, R, P on the platform).
parameters:
  g2x: {positive: true, value: 4.0}
  g3x: {value: 2.0}
  g3y: {positive: true, value: 3.5}
  nu1: {angle: true, value: 0.3}
  nu2: {angle: true, value: 2.0}
  nu3: {angle: true, value: -0.9}
  d1: {value: 0.2}
  d2: {value: -0.1}
  d3: {value: 0.15}
  a2x: {positive: true, value: 1.0}
  a3x: {value: 0.5}
  a3y: {positive: true, value: 0.9}
  mu1: {angle: true, value: 1.0}
  mu2: {angle: true, value: -0.5}
  mu3: {angle: true, value: 2.6}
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
  - {name: J7, type: P, links: [link4, link7], points: [[0, d1], [0, 0]],
     directions: [[1, 0], ["cos(mu1)", "sin(mu1)"]]}
  - {name: J8, type: P, links: [link5, link7], points: [[0, d2], [a2x, 0]],
     directions: [[1, 0], ["cos(mu2)", "sin(mu2)"]]}
  - {name: J9, type: P, links: [link6, link7], points: [[0, d3], [a3x, a3y]],
     directions: [[1, 0], ["cos(mu3)", "sin(mu3)"]]}
