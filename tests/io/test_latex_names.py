"""The optional `latex:` name of parameters and links (docs/format.md): kept when it is
math-mode text, refused with a located line otherwise."""
from __future__ import annotations

import pytest

from kcm_cli.io.loader import load_mechanism_text
from kcm_cli.io.model import MechanismError

BASE = """name: t
parameters:
  l1: {value: 1, positive: true, latex: %s}
links: [ground, {name: crank, latex: %s}]
base: ground
joints:
  - {type: R, links: [crank, ground], points: [[l1, 0], [0, 0]]}
"""


def test_latex_names_are_kept():
    m = load_mechanism_text(BASE % ("'\\ell_{1}'", "'A'"), "t.yaml")
    assert m.parameter("l1").latex == "\\ell_{1}" and m.links[1].latex == "A"
    assert m.links[0].latex == ""


@pytest.mark.parametrize("bad,why", [("'\\input{x}'", "refused: \\input"),
                                     ("'a{'", "unbalanced braces"),
                                     ("'$x$'", "math-mode LaTeX"),
                                     ("3", "a string")])
def test_bad_latex_names_are_located(bad, why):
    with pytest.raises(MechanismError) as e:
        load_mechanism_text(BASE % (bad, "'A'"), "t.yaml")
    assert any(p.startswith("t.yaml:3:") and "parameters.l1.latex" in p and why in p
               for p in e.value.problems), e.value.problems


def test_schema_knows_the_key():
    from kcm_cli.io.schema import schema

    s = schema()
    assert "latex" in s["$defs"]["link"]["oneOf"][1]["properties"]
