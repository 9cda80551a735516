# Hostile: numbers too big or too precise to be exact cheaply.
parameters:
  l1: 123456789012345678901234567890123456789012345678901234567890
  l2: 1.00000000000000000000000000000000000000000000000000001
  l3: 1e308
  l4: 0x7fffffffffffffffffffffffffffffff
links: [ground, bar]
base: ground
joints:
  - {type: R, links: [bar, ground], points: [["(10^16)^16", "9^9^9"], [1e-320, "2^2^2^2^2"]]}
