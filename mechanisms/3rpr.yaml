# The general 3-RPR planar parallel manipulator of the paper (Sec. 5, Fig. 3), with the
# joint coordinates of its Eq. (15); the KCM is Eq. (16) (some rows up to sign).
# Legs i = 1, 2, 3: base-side link i (R joint Ji on the ground), platform-side link i+3
# sliding on it (P joint J(i+3)), R joint J(i+6) on the platform link7.
name: 3-RPR
description: General 3-RPR planar parallel manipulator (three R-P-R legs).
parameters:
  d1: {value: 0.3}                # offsets of the slide lines; signed, so no assumption
  d2: {value: 0.2}
  d3: {value: 0.25}
  d4: {value: 0.35}
  d5: {value: 0.15}
  d6: {value: 0.1}
  b1: {positive: true, value: 4.0}   # base anchors (0, 0), (b1, 0), (b2 cos β, b2 sin β)
  b2: {positive: true, value: 3.0}
  beta: {angle: true, value: 1.2}
  a1: {positive: true, value: 1.5}   # platform anchors (0, 0), (a1, 0), (a2 cos α, a2 sin α)
  a2: {positive: true, value: 1.2}
  alpha: {angle: true, value: 0.9}
links: [ground, link1, link2, link3, link4, link5, link6, link7]
base: ground
joints:
  - {name: J1, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {name: J2, type: R, links: [link2, ground], points: [[0, 0], [b1, 0]]}
  - {name: J3, type: R, links: [link3, ground],
     points: [[0, 0], ["b2*cos(beta)", "b2*sin(beta)"]]}
  - {name: J4, type: P, links: [link4, link1], points: [[0, 0], [0, d1]],
     directions: [[1, 0], [1, 0]]}
  - {name: J5, type: P, links: [link5, link2], points: [[0, 0], [0, d2]],
     directions: [[1, 0], [1, 0]]}
  - {name: J6, type: P, links: [link6, link3], points: [[0, 0], [0, d3]],
     directions: [[1, 0], [1, 0]]}
  - {name: J7, type: R, links: [link4, link7], points: [[0, d4], [0, 0]]}
  - {name: J8, type: R, links: [link5, link7], points: [[0, d5], [a1, 0]]}
  - {name: J9, type: R, links: [link6, link7],
     points: [[0, d6], ["a2*cos(alpha)", "a2*sin(alpha)"]]}
