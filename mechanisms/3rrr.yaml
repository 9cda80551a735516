# The 3-RRR planar parallel manipulator of the paper's reference [1] (Cocke, Donelan,
# Gibson): base anchors (0, 0), (b1, 0), (b2 cos β, b2 sin β); leg i = 1, 2, 3 is link i
# (length li, R joint Ji on the ground) and link i+3 (length l(i+3)); platform link7 with
# anchors (0, 0), (a1, 0), (a2 cos α, a2 sin α). Joint numbers follow the 3-RPR file.
# Values: l1 = 2.3 (it was 2.0, which put the design ON two loop conditions at once,
# l1 - l2 + l4 + l5 - b1 + a1 = 0 and l1 - l3 + l4 + l6 - b2 + a2 = 0, both realised: a
# singular design); now a REGULAR design, `kcm check` margin 0.046 to the legs-2-3 loop.
name: 3-RRR
description: 3-RRR planar parallel manipulator (three R-R-R legs).
parameters:
  l1: {positive: true, value: 2.3}   # base-side links
  l2: {positive: true, value: 2.0}
  l3: {positive: true, value: 2.0}
  l4: {positive: true, value: 1.5}   # platform-side links
  l5: {positive: true, value: 1.5}
  l6: {positive: true, value: 1.5}
  b1: {positive: true, value: 4.0}
  b2: {positive: true, value: 4.0}
  beta: {angle: true, value: 1.0}
  a1: {positive: true, value: 1.0}
  a2: {positive: true, value: 1.0}
  alpha: {angle: true, value: 1.0}
links: [ground, link1, link2, link3, link4, link5, link6, link7]
base: ground
joints:
  - {name: J1, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {name: J2, type: R, links: [link2, ground], points: [[0, 0], [b1, 0]]}
  - {name: J3, type: R, links: [link3, ground],
     points: [[0, 0], ["b2*cos(beta)", "b2*sin(beta)"]]}
  - {name: J4, type: R, links: [link4, link1], points: [[0, 0], [l1, 0]]}
  - {name: J5, type: R, links: [link5, link2], points: [[0, 0], [l2, 0]]}
  - {name: J6, type: R, links: [link6, link3], points: [[0, 0], [l3, 0]]}
  - {name: J7, type: R, links: [link4, link7], points: [[l4, 0], [0, 0]]}
  - {name: J8, type: R, links: [link5, link7], points: [[l5, 0], [a1, 0]]}
  - {name: J9, type: R, links: [link6, link7],
     points: [[l6, 0], ["a2*cos(alpha)", "a2*sin(alpha)"]]}
