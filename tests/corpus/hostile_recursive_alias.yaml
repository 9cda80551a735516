# Hostile: an alias inside its own anchor.
links: &l [ground, *l]
base: ground
joints: []
