"""The JSON Schema (draft 2020-12) of the mechanism file, for editors and CI validators.

The schema is package data (``kcm_cli/mechanism.schema.json``). It describes the shape of a
file; the loader checks more than a schema can (declared symbols in expressions, known link
names, unique joint names, connectivity to the base), so a file the schema accepts may still
be refused by ``kcm`` — never the other way round for the catalogue.

>>> schema()["$schema"]
'https://json-schema.org/draft/2020-12/schema'
"""
from __future__ import annotations

import json
from importlib import resources

SCHEMA_FILE = "mechanism.schema.json"


def schema() -> dict:
    """The schema as a fresh dict (callers may change their copy)."""
    text = resources.files(__package__).joinpath(SCHEMA_FILE).read_text(encoding="utf-8")
    return json.loads(text)
