# Not YAML: a flow list that never ends.
# expect: 5:5: $: not valid YAML: expected ',' or ']', but got ':'
# schema: unloadable
links: [ground, bar
base: ground
