# Catalogue copy of tests/literature/stephenson3.yaml (its facts and oracle checks are there).
# Stephenson III six-bar linkage.
# Source: J. M. McCarthy and G. S. Soh, "Geometric Design of Linkages", 2nd ed., Springer
# 2010, ch. 3: a four-bar (frame, input, coupler, output) with an RR dyad added between the
# COUPLER and the FRAME; frame and coupler are the ternary links, not joined directly
# (Stephenson chain, ternary link fixed). L.-W. Tsai, "Mechanism Design", CRC 2001, ch. 2;
# R. L. Norton, "Design of Machinery", ch. 3 (six-bar dwell mechanisms of this kind).
#
# Frames and parameters:
#   ground (ternary): A0 = (0, 0), C0 = (g, 0),            g
#       E0 = e (cos eta, sin eta)                         e = |A0 E0|, eta
#   input (binary): A0 = (0, 0), B = (l1, 0)              l1
#   coupler (ternary): B = (0, 0), C = (b, 0),            b = |B C|
#       P = p (cos kappa, sin kappa)                      p = |B P|, kappa
#   output (binary): C0 = (0, 0), C = (c, 0)              c
#   link4 (dyad): P = (0, 0), M = (l4, 0)                 l4
#   link5 (dyad): E0 = (0, 0), M = (l5, 0)                l5
# Joints: J0 = A0, J1 = B, J2 = C, J3 = C0, J4 = P, J5 = M, J6 = E0.
# Loops: four-bar J0-J1-J2-J3; five-loops J0-J1-J4-J5-J6 and J3-J2-J4-J5-J6.
# Values: a Grashof crank-rocker four-bar (0.86 + 3.87 < 3.28 + 2.5) and a dyad that closes
# over the whole coupler curve: a REGULAR design (checked by tests/oracle).
name: Stephenson III six-bar
description: Four-bar with an RR dyad between coupler and frame (frame ternary).
parameters:
  g: {positive: true, value: 3.28}
  e: {positive: true, value: 4.09}
  eta: {angle: true, value: 1.05}
  l1: {positive: true, value: 0.86}
  b: {positive: true, value: 3.87}
  p: {positive: true, value: 1.95}
  kappa: {angle: true, value: 0.55}
  c: {positive: true, value: 2.5}
  l4: {positive: true, value: 2.63}
  l5: {positive: true, value: 2.11}
links: [ground, input, coupler, output, link4, link5]
base: ground
joints:
  - {name: J0, type: R, links: [input, ground], points: [[0, 0], [0, 0]]}
  - {name: J1, type: R, links: [coupler, input], points: [[0, 0], [l1, 0]]}
  - {name: J2, type: R, links: [coupler, output], points: [[b, 0], [c, 0]]}
  - {name: J3, type: R, links: [output, ground], points: [[0, 0], [g, 0]]}
  - {name: J4, type: R, links: [link4, coupler],
     points: [[0, 0], ["p*cos(kappa)", "p*sin(kappa)"]]}
  - {name: J5, type: R, links: [link4, link5], points: [[l4, 0], [l5, 0]]}
  - {name: J6, type: R, links: [link5, ground],
     points: [[0, 0], ["e*cos(eta)", "e*sin(eta)"]]}
