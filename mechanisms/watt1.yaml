# Catalogue copy of tests/literature/watt1.yaml (its facts and oracle checks are there).
# Watt I six-bar linkage.
# Source: J. M. McCarthy and G. S. Soh, "Geometric Design of Linkages", 2nd ed., Springer
# 2010, ch. 3 (six-bar linkages): a four-bar (frame, input, coupler, output) with an RR dyad
# added between the COUPLER and the OUTPUT, so the two ternary links (coupler, output) are
# joined directly and the frame is a binary link. Also L.-W. Tsai, "Mechanism Design:
# Enumeration of Kinematic Structures According to Function", CRC 2001, ch. 2 (the Watt
# chain with a binary link fixed). Note: issue 9's "Watt I" both-dyads formula has the
# shape of the ground-TERNARY inversion (Watt II below); see facts.py.
#
# Frames and parameters (lengths positive, angles enter through sin/cos):
#   ground (frame, binary): input pivot A0 = (0, 0), output pivot O = (g, 0).
#   input (binary): A0 = (0, 0), B = (l1, 0)              l1: input crank |A0 B|
#   coupler (ternary): B = (0, 0), E = (b, 0),            b: coupler side |B E|
#       P = E + p (-cos kappa, sin kappa)                 p: |E P|, kappa: angle at E
#                                                            from E->B to E->P (clockwise)
#   output (ternary): O = (0, 0), E = (c, 0),             c: output side |O E|
#       Q = E + q (-cos omega, sin omega)                 q: |E Q|, omega: angle at E
#                                                            from E->O to E->Q (clockwise)
#   link3 (dyad): P = (0, 0), M = (l3, 0)                 l3: |P M|
#   link4 (dyad): M = (0, 0), Q = (l4, 0)                 l4: |M Q|
# Joints: J0 = A0, J1 = B, J2 = E (the ternaries' shared joint), J3 = O, J4 = P, J5 = M,
# J6 = Q. Loop 1 = J0-J1-J2-J3 (the four-bar), loop 2 = J2-J4-J5-J6 (coupler, dyad, output).
# The values: a Grashof crank-rocker four-bar (1 + 3.5 < 3 + 2.5) and a dyad that closes,
# never straight nor folded, over the whole motion (|P Q| within [|p - q|, p + q] =
# [0.7, 2.3] inside [|l3 - l4|, l3 + l4] = [0.2, 3.2]): a REGULAR design (tests/oracle).
name: Watt I six-bar
description: Four-bar with an RR dyad between coupler and output (ternaries adjacent, frame binary).
parameters:
  g: {positive: true, value: 3.0}
  l1: {positive: true, value: 1.0}
  b: {positive: true, value: 3.5}
  c: {positive: true, value: 2.5}
  p: {positive: true, value: 1.5}
  kappa: {angle: true, value: 0.7}
  q: {positive: true, value: 0.8}
  omega: {angle: true, value: 2.0}
  l3: {positive: true, value: 1.7}
  l4: {positive: true, value: 1.5}
links: [ground, input, coupler, output, link3, link4]
base: ground
joints:
  - {name: J0, type: R, links: [input, ground], points: [[0, 0], [0, 0]]}
  - {name: J1, type: R, links: [coupler, input], points: [[0, 0], [l1, 0]]}
  - {name: J2, type: R, links: [coupler, output], points: [[b, 0], [c, 0]]}
  - {name: J3, type: R, links: [output, ground], points: [[0, 0], [g, 0]]}
  - {name: J4, type: R, links: [link3, coupler],
     points: [[0, 0], ["b - p*cos(kappa)", "p*sin(kappa)"]]}
  - {name: J5, type: R, links: [link4, link3], points: [[0, 0], [l3, 0]]}
  - {name: J6, type: R, links: [link4, output],
     points: [[l4, 0], ["c - q*cos(omega)", "q*sin(omega)"]]}
