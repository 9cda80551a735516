# Degenerate: nothing but the base: no mobile link, no joint (a 0 x 0 KCM).
name: base only
links: [ground]
base: ground
joints: []
