# Issue 12: a 15-character expression reused 121 times through a YAML alias: the
# expression budgets count every use. Property: refused, located.
parameters: {a: 1, b: 1, c: 1, d: 1, e: 1, f: 1, g: 1, h: 1, n: 1}
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[&e '(a+b+c)^9*(d-e)', 0], [0, 0]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
  - {type: R, links: [bar, ground], points: [[*e, *e], [*e, *e]]}
