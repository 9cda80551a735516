# Degenerate: the base is listed last and is not called ground; joints name it as minus.
name: base last
parameters:
  r: {positive: true, value: 1}
links: [crank, rod, slider, frame]
base: frame
joints:
  - {type: R, links: [crank, frame], points: [[0, 0], [0, 0]]}
  - {type: R, links: [rod, crank], points: [[0, 0], [r, 0]]}
  - {type: R, links: [slider, rod], points: [[0, 0], [3, 0]]}
  - {type: P, links: [frame, slider], points: [[0, 0.5], [0, 0]], directions: [[1, 0], [1, 0]]}
