# Stephenson I six-bar linkage.
# Source: J. M. McCarthy and G. S. Soh, "Geometric Design of Linkages", 2nd ed., Springer
# 2010, ch. 3: a four-bar (frame, input, coupler, output) with an RR dyad added between the
# INPUT and the OUTPUT; the input and output are the ternary links, not joined to each
# other (Stephenson chain), and the frame is the binary link joining both of them.
# L.-W. Tsai, "Mechanism Design", CRC 2001, ch. 2 (Stephenson chain, fixed binary link
# adjacent to both ternary links).
#
# Frames and parameters:
#   ground (binary): A0 = (0, 0), C0 = (g, 0)              g
#   input (ternary): A0 = (0, 0), B = (l1, 0),            l1 = |A0 B|
#       P = p (cos kappa, sin kappa)                      p = |A0 P|, kappa
#   coupler (binary): B = (0, 0), C = (l2, 0)             l2
#   output (ternary): C0 = (0, 0), C = (c, 0),            c = |C0 C|
#       Q = q (cos omega, sin omega)                      q = |C0 Q|, omega
#   link3 (dyad): P = (0, 0), M = (l3, 0)                 l3
#   link4 (dyad): M = (0, 0), Q = (l4, 0)                 l4
# Joints: J0 = A0, J1 = B, J2 = C, J3 = C0, J4 = P, J5 = M, J6 = Q.
# Loops: four-bar J0-J1-J2-J3; five-bar J0-J4-J5-J6-J3 (frame, input, dyad, output);
# floating five-loop J1-J2-J6-J5-J4.
# Values: a Grashof crank-rocker four-bar (1.01 + 2.97 < 2.8 + 2.75) and a dyad that always
# closes (|P Q| within [g - p - q, g + p + q] = [0.77, 5.17] inside [|l3 - l4|, l3 + l4] =
# [0.22, 6.24]): a REGULAR design, about 0.2 L from the nearest singular design found.
name: Stephenson I six-bar
description: Four-bar with an RR dyad between input and output (frame binary, ternaries not adjacent).
parameters:
  g: {positive: true, value: 2.97}
  l1: {positive: true, value: 1.01}
  p: {positive: true, value: 0.8}
  kappa: {angle: true, value: 1.02}
  l2: {positive: true, value: 2.8}
  c: {positive: true, value: 2.75}
  q: {positive: true, value: 1.4}
  omega: {angle: true, value: 2.15}
  l3: {positive: true, value: 3.23}
  l4: {positive: true, value: 3.01}
links: [ground, input, coupler, output, link3, link4]
base: ground
joints:
  - {name: J0, type: R, links: [input, ground], points: [[0, 0], [0, 0]]}
  - {name: J1, type: R, links: [coupler, input], points: [[0, 0], [l1, 0]]}
  - {name: J2, type: R, links: [coupler, output], points: [[l2, 0], [c, 0]]}
  - {name: J3, type: R, links: [output, ground], points: [[0, 0], [g, 0]]}
  - {name: J4, type: R, links: [link3, input],
     points: [[0, 0], ["p*cos(kappa)", "p*sin(kappa)"]]}
  - {name: J5, type: R, links: [link4, link3], points: [[0, 0], [l3, 0]]}
  - {name: J6, type: R, links: [link4, output],
     points: [[l4, 0], ["q*cos(omega)", "q*sin(omega)"]]}
