# Hostile: a catalogue file cut in the middle of a flow mapping.
name: RRRP linkage
parameters:
  d0: {positive: true, value: 1.0}
  l1: {positive: true, val