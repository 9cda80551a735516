# Nothing but a comment.
# expect: 1:1: $: empty file
# schema: rejects
