# Links that no joint connects to the base.
# expect: 5:24: links[2]: link 'link2' is not connected to the base
# expect: 5:31: links[3]: link 'link3' is not connected to the base
# schema: inexpressible
links: [ground, link1, link2, link3]
base: ground
joints:
  - {type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {type: R, links: [link3, link2], points: [[0, 0], [1, 0]]}
