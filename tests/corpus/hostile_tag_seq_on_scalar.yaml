# Issue 12: links: !!seq ab. Property: a located error, no crash.
links: !!seq ab
base: ground
joints: []
