# Hostile: exotic standard tags (set, omap, binary, timestamp) and complex keys.
parameters: !!set {a, b}
links: !!omap [ground: 1, bar: 2]
base: !!binary Z3JvdW5k
joints:
  ? [complex, key]
  : 1
