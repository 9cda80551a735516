# Hostile: every key with a value of the wrong type.
name: [not, a, string]
description: {a: 1}
parameters: [l1, l2]
links: ground
base: [ground]
joints:
  a: 1
