"""Stage 1, input: a mechanism file (or text) in, a validated `Mechanism` out.

`loader` composes YAML with bounded work and validates every key, collecting all problems
as `FILE:LINE:COL: path: reason` (`MechanismError`); `expressions` is the safe parser of
coordinates (never `eval`); `model` holds the frozen dataclasses every later stage reads;
`design` turns a mechanism and overrides into numeric designs; `schema` is the JSON Schema of
the file format. Only this stage imports yaml.
"""
