# A control character (U+0007) is not allowed in YAML.
# expect: 5:10: $: not valid YAML: unacceptable character #x0007: special characters are not allowed
# schema: unloadable
links: [ground, bar]
base: ground
