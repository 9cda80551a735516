# Issue 12: OSC 52 (writes the clipboard) and ESC[8m (hidden text) in the name, raw
# on the terminal. Property: a located error; the message shows them escaped.
name: "X\e]52;c;cHduZWQ=\aY\e[8mZ"
parameters: {l: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[l, 0], [0, 0]]}
