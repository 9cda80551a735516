# Hostile: tabs used for indentation (YAML forbids them).
links: [ground, bar]
base: ground
joints:
	- {type: R, links: [bar, ground], points: [[1, 0], [0, 0]]}
