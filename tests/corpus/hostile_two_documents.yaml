# Hostile: two documents.
links: [ground]
base: ground
joints: []
---
links: [other]
