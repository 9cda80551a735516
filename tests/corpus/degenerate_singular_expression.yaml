# Degenerate: coordinates that are not finite or not real at the file's values
# (1/(l1 - l2) with l1 = l2; sqrt(l3 - 2) with l3 = 1).
name: bad values
parameters:
  l1: {value: 1.0}
  l2: {value: 1.0}
  l3: {value: 1.0}
links: [ground, crank, coupler, rocker]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [coupler, crank], points: [[0, 0], ["1/(l1 - l2)", 0]]}
  - {type: R, links: [rocker, coupler], points: [["sqrt(l3 - 2)", 0], [2, 0]]}
  - {type: R, links: [rocker, ground], points: [[0, 0], [3, 0]]}
