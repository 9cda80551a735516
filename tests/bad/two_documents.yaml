# Two YAML documents in one file.
# expect: 7:1: $: not valid YAML: expected a single document in the stream, but found another document
# schema: unloadable
links: [ground]
base: ground
joints: []
---
links: [ground]
