# Not UTF-8: a Latin-1 byte in a name.
# expect: 4:18: $: not UTF-8 text (byte 0xe4)
# schema: unloadable
links: [ground, bär]
base: ground
joints: []
