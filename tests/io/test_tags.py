"""Issue 12: every YAML tag in every slot of a mechanism file is typed before use.

A tagged node is read by YAML's own rules: a standard tag that does not fit the node
(`!!map xy`, a scalar tagged as a mapping) or a tagged scalar its tag cannot construct
(`!!int "abc"`, `!!float "."`, `!!bool maybe`) is one located refusal; an unknown tag
(`!python/object`) is named. Never a crash: 67 slot × tag combinations crashed before.
"""
from __future__ import annotations

import itertools

import pytest
import sympy

from clirun import LOCATED
from kcm_cli.io.loader import load_mechanism_text
from kcm_cli.io.model import MechanismError

TEMPLATE = """name: @name@
description: @description@
parameters: {l: @l@, e: {value: @value@, positive: @flag@}}
links: @links@
base: @base@
joints:
  - {type: @type@, links: [bar, ground], points: [[@x@, 0], [0, 0]]}
  - {type: P, links: [block, bar], points: [[0, 0], [0, e]], directions: [[@dx@, 0], [1, 0]]}
  - @joint@
"""
DEFAULTS = {"name": "t", "description": "d", "l": "1", "value": "2", "flag": "true",
            "links": "[ground, bar, block]", "base": "ground", "type": "R", "x": "l",
            "dx": "1", "joint": "{type: R, links: [block, ground], points: [[0, 1], [0, 0]]}"}
TAGS = ["!!map", "!!seq", "!!str", "!!int", "!!float", "!!bool", "!!null", "!!timestamp",
        "!!binary", "!!set", "!!omap", "!!pairs", "!!merge", "!python/object:os.system",
        "!custom"]
VALUES = ['"abc"', '""', '"0x"', '"-"', '"."', "maybe", "1", "ab", '"1.5"', "[a, b]",
          "{a: 1}"]


def _load(text):
    try:
        load_mechanism_text(text, "t.yaml")
    except MechanismError as err:
        return err.problems
    return []


@pytest.mark.parametrize("slot", sorted(DEFAULTS))
def test_every_tag_in_every_slot_is_a_located_error_or_accepted(slot):
    crashes = []
    for tag, value in itertools.product(TAGS, VALUES):
        text = TEMPLATE
        for key, default in DEFAULTS.items():
            text = text.replace(f"@{key}@", f"{tag} {value}" if key == slot else default)
        try:
            problems = _load(text)
        except Exception as err:  # noqa: BLE001 - what the CLI called an internal error
            crashes.append(f"{tag} {value}: {type(err).__name__}: {err}")
            continue
        bad = [p for p in problems if not LOCATED.match(p)]
        assert not bad, (tag, value, bad)
    assert not crashes, crashes[:5]


@pytest.mark.parametrize("text, message", [
    ("!!map xy\n", "1:1: $: bad YAML tag: tag '!!map' on a scalar"),
    ("links: !!seq ab\nbase: ground\njoints: []\n", "1:8: $: bad YAML tag: tag '!!seq' on a scalar"),
    ("parameters: {l: {value: !!int \"abc\"}}\n", "1:25: $: bad YAML tag: 'abc' is not a valid '!!int' value"),
    ("parameters: {l: {value: !!int \"\"}}\n", "1:25: $: bad YAML tag: '' is not a valid '!!int' value"),
    ("parameters: {l: {value: !!int \"0x\"}}\n", "1:25: $: bad YAML tag: '0x' is not a valid '!!int' value"),
    ("parameters: {l: {value: !!float \".\"}}\n", "1:25: $: bad YAML tag: '.' is not a valid '!!float' value"),
    ("parameters: {l: {value: 1, positive: !!bool maybe}}\n",
     "1:38: $: bad YAML tag: 'maybe' is not a valid '!!bool' value"),
    ("links: !!str [a]\n", "1:8: $: bad YAML tag: tag '!!str' on a list"),
    ("links: !!seq {a: 1}\n", "1:8: $: bad YAML tag: tag '!!seq' on a mapping"),
])
def test_tag_refusals_are_located(text, message):
    assert _load(text)[0] == f"t.yaml:{message}"


def test_tags_that_fit_are_read_by_yamls_rules():
    text = TEMPLATE
    for key, default in DEFAULTS.items():
        text = text.replace(f"@{key}@", default)
    text = text.replace("value: 2", "value: !!int \"0x2\"").replace("positive: true",
                                                                      "positive: !!bool yes")
    mech = load_mechanism_text(text.replace("[[l, 0]", "[[!!float \"1.5\", 0]"), "t.yaml")
    assert [p.value for p in mech.parameters] == [1.0, 2.0]
    assert mech.parameters[1].positive and mech.joints[0].points[0][0] == sympy.Rational(3, 2)
