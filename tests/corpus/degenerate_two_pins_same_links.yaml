# Degenerate: two R joints between the same pair of links: the link is welded to the base,
# mu = -1, and the two pin reactions always balance (corank >= 1 everywhere).
name: two pins on one pair
links: [ground, plate]
base: ground
joints:
  - {type: R, links: [plate, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [plate, ground], points: [[1, 0], [1, 0]]}
