# Degenerate: a link joined to nothing: refused by the loader (exit 2).
name: disconnected
links: [ground, a, floating]
base: ground
joints:
  - {type: R, links: [a, ground], points: [[0, 0], [0, 0]]}
