"""Shared, cached test cases for tests/oracle and tests/literature (one pytest process:
models are lambdified once, constructions made once)."""
from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path

HERE = Path(__file__).resolve().parent
LIT = HERE.parent / "literature"
ROOT = HERE.parents[1]
MECHANISMS = ROOT / "mechanisms"
for p in (HERE, LIT):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

import oracle  # noqa: E402
import facts  # noqa: E402
import generate  # noqa: E402

LITERATURE = sorted(facts.COMPONENTS)  # the literature files with facts


@lru_cache(maxsize=None)
def model(name: str):
    """A literature file (e.g. 'watt1.yaml'), a catalogue file ('mechanisms/rrrp.yaml') or a
    generated one ('gen:chain:2', 'gen:bent:4', 'gen:watt1_rcc', 'gen:fourbar')."""
    if name.startswith("gen:"):
        kind, *arg = name[4:].split(":")
        text = {"chain": lambda: generate.fourbar_chain(int(arg[0])),
                "bent": lambda: generate.bent_6r(int(arg[0])),
                "watt1_rcc": generate.watt1_rest_cannot_close,
                "fourbar": generate.fourbar}[kind]()
        m = oracle.load_text(text, name)
    elif name.startswith("mechanisms/"):
        m = oracle.load(ROOT / name)
    else:
        m = oracle.load(LIT / name)
    oracle.numeric(m)
    return m


def file_design(name: str):
    m = model(name)
    return oracle.design_dict(m, oracle.design_vector(m))


def component(name: str, cid: str):
    for c in facts.COMPONENTS[name]:
        if c.id == cid:
            return c
    raise KeyError(cid)


@lru_cache(maxsize=None)
def construction(name: str, cid: str, seed: int = 0):
    """A constructed design on a component of `facts.COMPONENTS[name]` (start: the file's
    design, or `facts.CONSTRUCTION_STARTS`)."""
    m = model(name)
    start = dict(file_design(name))
    start.update(facts.CONSTRUCTION_STARTS.get((name, cid), {}))
    comp = component(name, cid)
    return oracle.construct_singular_design(m, comp.support, design=start, seed=seed,
                                            attempts=32, max_distance=3.0, first=True)


@lru_cache(maxsize=None)
def construction_support(name: str, support: tuple, seed: int = 0):
    """A constructed design with a self-stress on `support` (for generated mechanisms)."""
    return oracle.construct_singular_design(model(name), list(support), seed=seed,
                                            attempts=32, max_distance=3.0, first=True)


def rrr_legs12_designs():
    """3rrr_general.yaml at the file's lengths with b2x solved from each legs-1-2 factor
    b2x = e1 l1 + e4 l4 + ea a2x + e5 l5 + e2 l2 (B1 B2 stays the x axis; the factor audit
    of FINDINGS): [(signs, design, whether the third leg closes)] by the hand-derived
    `facts.rrr_two_legs_region`."""
    import itertools

    d = file_design("3rrr_general.yaml")
    out = []
    for e1, e4, ea, e5, e2 in itertools.product((1, -1), repeat=5):
        b = e1 * d["l1"] + e4 * d["l4"] + ea * d["a2x"] + e5 * d["l5"] + e2 * d["l2"]
        if b > 0.3:
            dd = dict(d, b2x=b)
            reg = [r for r in facts.rrr_two_legs_region(dd, 1, 2) if r["value"] < 1e-12]
            out.append(((e1, e4, ea, e5, e2), dd, any(r["closes"] for r in reg)))
    return out
