# Valid: a BOM, CRLF line ends and tabs in a comment.
links: [ground, bar]	# tab
base: ground
joints:
  - {type: R, links: [bar, ground], points: [[1, 0], [0, 0]]}
