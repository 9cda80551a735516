# The offset slider-crank (an RRRP linkage with the slide on the ground), e.g. Norton,
# "Design of Machinery", ch. 4: crank r about the origin, coupler l, and the slider's line
# y = e parallel to the x axis of the ground.
name: offset slider-crank
description: Offset slider-crank; the slider moves along a line of the ground at offset e.
parameters:
  r: {positive: true, value: 1.0}    # crank
  l: {positive: true, value: 3.0}    # coupler (l > r + e: the crank turns fully)
  e: {positive: true, value: 0.5}    # offset of the slide line
links: [ground, crank, coupler, slider]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [r, 0]]}
  - {type: R, links: [slider, coupler], points: [[0, 0], [l, 0]]}
  - {type: P, links: [slider, ground], points: [[0, 0], [0, e]],
     directions: [[1, 0], [1, 0]]}
