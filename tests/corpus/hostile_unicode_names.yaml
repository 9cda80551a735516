# Hostile: names that are not ASCII identifiers (Unicode, emoji, look-alikes).
name: "Mécanisme ⚙"
parameters:
  ℓ1: 1
  "l\u200b2": 2
links: [grönd, 链接, "bar\U0001F600", ground]
base: ground
joints:
  - {type: R, links: [链接, ground], points: [[ℓ1, 0], [0, 0]]}
