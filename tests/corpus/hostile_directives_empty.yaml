# Hostile: directives and an empty document.
%YAML 1.1
%TAG ! tag:evil.example.com,2000:
---
...
