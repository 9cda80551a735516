# Issue 12: one loop of seven R joints, links off the x axis (numbers only): sign
# families of 2^(square-root arms) linear forms. Property: --timeout ends it (exit 3).
links: [ground, b1, b2, b3, b4, b5, b6]
base: ground
joints:
  - {type: R, links: [b1, ground], points: [[0, 0], [1, 1]]}
  - {type: R, links: [b2, b1], points: [[0, 0], [2, 1]]}
  - {type: R, links: [b3, b2], points: [[0, 0], [3, 1]]}
  - {type: R, links: [b4, b3], points: [[0, 0], [4, 1]]}
  - {type: R, links: [b5, b4], points: [[0, 0], [5, 1]]}
  - {type: R, links: [b6, b5], points: [[0, 0], [6, 1]]}
  - {type: R, links: [ground, b6], points: [[0, 0], [7, 1]]}
