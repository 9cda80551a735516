"""The JSON Schema (draft 2020-12) of the mechanism file, for editors and CI validators, and
the key sets the loader reads from it.

The schema is package data (``kcm_cli/io/mechanism.schema.json``). It describes the shape of
a file; the loader checks more than a schema can (declared symbols in expressions, known
link names, unique joint names, connectivity to the base), so a file the schema accepts may
still be refused by ``kcm`` — never the other way round for the catalogue. Which keys each
section allows, which are required and which joint types exist are read from the schema
(`key_sets`), so the two cannot disagree.

>>> schema()["$schema"]
'https://json-schema.org/draft/2020-12/schema'
>>> keys = key_sets()
>>> keys.required_top, keys.joint_types
(('links', 'base', 'joints'), ('R', 'P'))
"""
from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from importlib import resources
from typing import Tuple

SCHEMA_FILE = "mechanism.schema.json"


def schema() -> dict:
    """The schema as a fresh dict (callers may change their copy)."""
    return json.loads(_text())


@functools.lru_cache(maxsize=1)
def _text() -> str:
    return resources.files(__package__).joinpath(SCHEMA_FILE).read_text(encoding="utf-8")


@dataclass(frozen=True)
class KeySets:
    """The keys of each section of the file, in the schema's order."""

    top: Tuple[str, ...]  # the document's keys
    required_top: Tuple[str, ...]
    parameter: Tuple[str, ...]  # of a parameter written as a mapping
    link: Tuple[str, ...]  # of a link written as a mapping
    joint: Tuple[str, ...]
    joint_types: Tuple[str, ...]  # the values of a joint's `type`


def _object_form(defn: dict) -> dict:
    """The mapping alternative of a `oneOf` (a parameter or a link may be a scalar)."""
    return next(alt for alt in defn["oneOf"] if alt.get("type") == "object")


@functools.lru_cache(maxsize=1)
def key_sets() -> KeySets:
    """The key sets of the schema (read once)."""
    s = schema()
    joint = s["$defs"]["joint"]
    return KeySets(top=tuple(s["properties"]), required_top=tuple(s["required"]),
                   parameter=tuple(_object_form(s["$defs"]["parameter"])["properties"]),
                   link=tuple(_object_form(s["$defs"]["link"])["properties"]),
                   joint=tuple(joint["properties"]),
                   joint_types=tuple(joint["properties"]["type"]["enum"]))
