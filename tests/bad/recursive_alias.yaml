# An alias inside the node it names.
# expect: 4:20: $: refused: recursive alias '*a'
# schema: skip
links: &a [ground, *a]
base: ground
joints: []
