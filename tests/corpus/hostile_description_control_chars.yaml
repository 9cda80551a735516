# Issue 12: control characters in a description made draw write an SVG that is not
# well-formed XML. Property: a located error.
description: "a\x01b\x0cc\x7f"
parameters: {l: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[l, 0], [0, 0]]}
