# Issue 12: a lone surrogate in the name crashed graph, analyze, LaTeX, draw, report.
# Property: a located error (names are printable).
name: "bad\ud800name"
parameters: {l: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[l, 0], [0, 0]]}
