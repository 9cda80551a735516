# Stephenson II six-bar linkage.
# Source: J. M. McCarthy and G. S. Soh, "Geometric Design of Linkages", 2nd ed., Springer
# 2010, ch. 3: the Stephenson chain (ternary links not joined directly) with its frame a
# binary link of the five-link loop, i.e. a binary link joined to only one ternary link.
# L.-W. Tsai, "Mechanism Design", CRC 2001, ch. 2 (Stephenson chain, fixed binary link
# adjacent to one ternary link).
#
# Frames and parameters:
#   ground (binary): A0 = (0, 0), D0 = (g, 0)              g
#   tern1 (ternary, pivoted at A0): A0 = (0, 0), B = (b, 0),   b = |A0 B|
#       P = p (cos kappa, sin kappa)                      p = |A0 P|, kappa
#   link1 (binary): B = (0, 0), C = (l1, 0)               l1
#   link2 (binary): P = (0, 0), Q = (l2, 0)               l2
#   tern2 (ternary, floating): C = (0, 0), Q = (h, 0),    h = |C Q|
#       D = e (cos omega, sin omega)                      e = |C D|, omega
#   crank (binary): D0 = (0, 0), D = (l3, 0)              l3
# Joints: J0 = A0, J1 = B, J2 = C, J3 = P, J4 = Q, J5 = D, J6 = D0.
# Loops: floating four-loop J1-J2-J4-J3 (tern1, link1, tern2, link2); five-loops
# J0-J1-J2-J5-J6 and J0-J3-J4-J5-J6 with the frame.
# Values chosen to assemble and to be REGULAR (checked by tests/oracle).
name: Stephenson II six-bar
description: Stephenson chain with a binary link of the five-link loop fixed.
parameters:
  g: {positive: true, value: 3.4}
  b: {positive: true, value: 1.93}
  p: {positive: true, value: 1.45}
  kappa: {angle: true, value: 1.24}
  l1: {positive: true, value: 2.43}
  l2: {positive: true, value: 2.75}
  h: {positive: true, value: 2.2}
  e: {positive: true, value: 1.55}
  omega: {angle: true, value: 1.82}
  l3: {positive: true, value: 0.98}
links: [ground, tern1, link1, link2, tern2, crank]
base: ground
joints:
  - {name: J0, type: R, links: [tern1, ground], points: [[0, 0], [0, 0]]}
  - {name: J1, type: R, links: [link1, tern1], points: [[0, 0], [b, 0]]}
  - {name: J2, type: R, links: [link1, tern2], points: [[l1, 0], [0, 0]]}
  - {name: J3, type: R, links: [link2, tern1],
     points: [[0, 0], ["p*cos(kappa)", "p*sin(kappa)"]]}
  - {name: J4, type: R, links: [link2, tern2], points: [[l2, 0], [h, 0]]}
  - {name: J5, type: R, links: [tern2, crank],
     points: [["e*cos(omega)", "e*sin(omega)"], [l3, 0]]}
  - {name: J6, type: R, links: [crank, ground], points: [[0, 0], [g, 0]]}
