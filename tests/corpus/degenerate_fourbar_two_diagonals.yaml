# Degenerate: a four-bar with both diagonals: k = 5, t = 8, mu = -1 (over-constrained).
# The lengths are those of one real configuration (O = (0, 0), A = (0, 1), P = (3, 4),
# G = (3, 0); no triangle flat), so it assembles, and JF has corank >= 1 everywhere.
name: four-bar with two diagonals
links: [ground, crank, coupler, rocker, diag1, diag2]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], [1, 0]]}
  - {type: R, links: [rocker, coupler], points: [[4, 0], ["sqrt(18)", 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [3, 0]]}
  - {type: R, links: [diag1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [diag1, coupler], points: [[5, 0], ["sqrt(18)", 0]]}
  - {type: R, links: [diag2, ground], points: [[0, 0], [3, 0]]}
  - {type: R, links: [diag2, crank], points: [["sqrt(10)", 0], [1, 0]]}
