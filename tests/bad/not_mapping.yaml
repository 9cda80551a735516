# A list at the top, not a mapping.
# expect: 4:1: $: expected a mapping
# schema: rejects
- ground
- bar
