# Several problems in one file: every one is reported, in file order.
# expect: 13:31: parameters.l1.value: value -2 violates positive: true
# expect: 14:3: parameters.pi: reserved name 'pi'
# expect: 15:31: links[3]: duplicate name 'link1'
# expect: 19:12: joints[1].type: unknown joint type 'X'
# expect: 19:56: joints[1].points[1][0]: undeclared symbol 'q'
# expect: 20:5: joints[2].directions: missing key 'directions'
# expect: 20:30: joints[2].links: unknown link 'leg9'
# expect: 21:1: colour: unknown key 'colour'
# schema: rejects
name: many errors
parameters:
  l1: {positive: true, value: -2}
  pi: 1
links: [ground, link1, link2, link1]
base: ground
joints:
  - {type: R, links: [link1, ground], points: [[0, 0], [0, 0]]}
  - {type: X, links: [link2, link1], points: [[0, 0], [q, 0]]}
  - {type: P, links: [link2, leg9], points: [[0, 0], [l1, 0]]}
colour: red
