# Issue 12: a plain chain of 16 R joints along x (17 links). Property: it ends within
# its --timeout: the answer, or exit 3 (never exit 0 after the budget).
links: [ground, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13, b14, b15, b16]
base: ground
joints:
  - {type: R, links: [b1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [b2, b1], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b3, b2], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b4, b3], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b5, b4], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b6, b5], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b7, b6], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b8, b7], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b9, b8], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b10, b9], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b11, b10], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b12, b11], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b13, b12], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b14, b13], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b15, b14], points: [[0, 0], [1, 0]]}
  - {type: R, links: [b16, b15], points: [[0, 0], [1, 0]]}
