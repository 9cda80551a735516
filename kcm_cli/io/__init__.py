"""Stage 1, input: a mechanism file (or text) and design overrides in; a validated
`Mechanism` and numeric `Design`s out.

- `loader`: `load_mechanism`, `load_mechanism_text` — size checked first, then
  `yamlcompose` (bounded YAML composition; the only module that imports yaml), then the
  section walk of `sections`, reading nodes with `reader`. Every problem is collected as
  ``FILE:LINE:COL: path: reason`` and raised once (`MechanismError`).
- `schema`: the JSON Schema of the file (``mechanism.schema.json``); the loader's key sets
  and joint types are read from it.
- `expressions`: the safe parser of coordinates (never `eval`); `printing` writes
  expressions back in the same grammar.
- `model`: the frozen dataclasses every later stage reads.
- `design`: the one design resolver, `resolve_design` (file values + overrides +
  assumptions + coordinates finite and real there) → `Design`, or `DesignError`.
"""
