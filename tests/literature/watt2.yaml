# Watt II six-bar linkage: two four-bars in series.
# Source: J. M. McCarthy and G. S. Soh, "Geometric Design of Linkages", 2nd ed., Springer
# 2010, ch. 3: a four-bar (frame, input, coupler, output) with an RR dyad added between the
# OUTPUT and the FRAME; the frame and the output (the first loop's rocker, the second loop's
# crank) are the two ternary links, joined directly. L.-W. Tsai, "Mechanism Design", CRC
# 2001, ch. 2 (Watt chain, a ternary link fixed).
#
# Frames and parameters:
#   ground (ternary): rocker pivot O = (0, 0), input pivot A0 = (g1, 0),
#       output pivot C0 = g2 (cos eta, sin eta)            g1 = |O A0|, g2 = |O C0|, eta
#   input (binary): A0 = (0, 0), B = (l1, 0)              l1
#   coupler1 (binary): B = (0, 0), A = (l2, 0)            l2
#   rocker (ternary): O = (0, 0), A = (a, 0),             a = |O A|
#       C = c (cos zeta, sin zeta)                        c = |O C|, zeta
#   coupler2 (binary): C = (0, 0), D = (l3, 0)            l3
#   output (binary): C0 = (0, 0), D = (l4, 0)             l4
# Joints: J0 = A0, J1 = B, J2 = A, J3 = O, J4 = C, J5 = D, J6 = C0.
# Dyads: A0-B-A (l1, l2) and C-D-C0 (l3, l4); loop 1 = J0-J1-J2-J3, loop 2 = J3-J4-J5-J6.
# Values: loop 1 a Grashof crank-rocker (1 + 3.5 < 3 + 2.5), loop 2 closes for every
# rocker angle (|C C0| within [1.8, 4.2] inside [|l3 - l4|, l3 + l4] = [0.6, 5.8]):
# a REGULAR design.
name: Watt II six-bar
description: Two four-bar loops in series sharing the ternary rocker (frame ternary).
parameters:
  g1: {positive: true, value: 3.0}
  g2: {positive: true, value: 3.0}
  eta: {angle: true, value: 1.9}
  l1: {positive: true, value: 1.0}
  l2: {positive: true, value: 3.5}
  a: {positive: true, value: 2.5}
  c: {positive: true, value: 1.2}
  zeta: {angle: true, value: 2.2}
  l3: {positive: true, value: 3.2}
  l4: {positive: true, value: 2.6}
links: [ground, input, coupler1, rocker, coupler2, output]
base: ground
joints:
  - {name: J0, type: R, links: [input, ground], points: [[0, 0], [g1, 0]]}
  - {name: J1, type: R, links: [coupler1, input], points: [[0, 0], [l1, 0]]}
  - {name: J2, type: R, links: [coupler1, rocker], points: [[l2, 0], [a, 0]]}
  - {name: J3, type: R, links: [rocker, ground], points: [[0, 0], [0, 0]]}
  - {name: J4, type: R, links: [coupler2, rocker],
     points: [[0, 0], ["c*cos(zeta)", "c*sin(zeta)"]]}
  - {name: J5, type: R, links: [coupler2, output], points: [[l3, 0], [l4, 0]]}
  - {name: J6, type: R, links: [output, ground],
     points: [[0, 0], ["g2*cos(eta)", "g2*sin(eta)"]]}
