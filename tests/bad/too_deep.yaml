# Nesting far deeper than the format needs.
# expect: 4:27: $: refused: nested deeper than 20 levels
# schema: rejects
links: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[ground]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]
base: ground
joints: []
