# Degenerate: a four-bar whose crank has length 0 (its two joints coincide): the crank spins
# on a fixed triangle (coupler 3, rocker 2, ground 3), which is never flat: regular.
name: zero-length crank
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [0, 0]]}
  - {type: R, links: [rocker, coupler], points: [[2, 0], [3, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [3, 0]]}
