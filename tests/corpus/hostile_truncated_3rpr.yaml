# Hostile: a catalogue file cut inside a joint list.
links: [ground, link1, link2]
base: ground
joints:
  - {name: J1, type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {name: J2, type: R, links: [link2, link1], points: [[0, 0], [b1