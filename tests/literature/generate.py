"""Mechanism families as kcm YAML text (FORMAT.md), for tests and benchmarks (issue 9).

- `fourbar_chain(m)`: m four-bar loops in series (a Watt-II-type chain).
- `bent_6r(r)`: a single 6R loop with r of its 6 links bent.
- `watt1_rest_cannot_close()`: a Watt I design ON a loop-1 factor whose dyad cannot close at
  the only flattened configuration: a REGULAR design on a loop factor.
- `fourbar(a, b, c, d)`: the four-bar with Barker's letters (frame d, input a, coupler b,
  output c), for the Grashof/Barker classification.

Every function returns YAML text that `kcm graph` loads; parameters are symbolic (lengths
`positive: true`, angles `angle: true`) with values giving a regular, assembling design
(checked by tests/oracle/test_oracle.py and tests/literature/test_literature.py).
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional

HERE = Path(__file__).resolve().parent


def _num(v: float) -> str:
    return repr(float(round(v, 6)))


def _params(lines: List[str], spec: Dict[str, tuple]) -> None:
    lines.append("parameters:")
    for name, (value, kind) in spec.items():
        flag = "angle: true" if kind == "angle" else "positive: true"
        lines.append(f"  {name}: {{{flag}, value: {_num(value)}}}")


# ------------------------------------------------------------------ four-bar chains


def fourbar_chain_values(m: int) -> Dict[str, float]:
    """The default design of `fourbar_chain(m)`: every loop a Grashof crank-rocker for its
    input arm (input ≈ 1 shortest, 1 + 3.5 < 3 + 2.5), perturbed loop by loop so no two
    loops are alike."""
    v: Dict[str, float] = {"r0": 1.0}
    for k in range(1, m + 1):
        v[f"f{k}"] = 3.0 + 0.07 * k
        v[f"c{k}"] = 3.5 + 0.05 * k
        v[f"r{k}"] = 2.5 - 0.04 * k
        if k < m:
            v[f"s{k}"] = 1.0 - 0.03 * k
            v[f"psi{k}"] = 2.0 + 0.15 * k
    return v


def fourbar_chain(m: int, values: Optional[Dict[str, float]] = None) -> str:
    """m four-bar loops in series, each new loop sharing a link with the previous one.

    Precisely (a generalised Watt II; m = 1 is the four-bar, m = 2 the Watt II):
    - the ground carries m + 1 pivots P0 = (0, 0), Pk = (f1 + ... + fk, 0) on its x axis;
    - `crank` (= rocker0) turns about P0 and has the arm X1 = (r0, 0);
    - loop k (k = 1..m) is ground – rocker(k−1) – coupler k – rocker k – ground: coupler k
      (length ck) joins the point Xk of rocker(k−1) to the point Yk = (rk, 0) of rocker k,
      which turns about Pk;
    - rocker k (1 ≤ k < m) is ternary: besides Pk = (0, 0) and Yk = (rk, 0) it carries
      X(k+1) = sk (cos psik, sin psik), the input arm of loop k + 1. So loop k + 1 shares
      rocker k (and the ground) with loop k.
    Joints: A0 (crank on the ground at P0) and, for each loop k, Xk (coupler k on
    rocker k−1), Yk (coupler k on rocker k), Pk (rocker k on the ground); loop k is
    {P(k−1), Xk, Yk, Pk} (P0 is A0). k = 2m + 1 mobile links, t = 3m + 1 joints, μ = 1.

    Expected (tests/literature/facts.py, checked by the oracle for small m): the
    codimension-1 components are the m(m + 1)/2 = m + m(m − 1)/2 unions of consecutive
    loops i..j: for i = j the loop flattened (fi ± input ± ci ± ri = 0, the rest
    closing), for i < j the two end chains straight (input arm of loop i with coupler i;
    coupler j with rocker j) with the ternary rockers between balanced.
    """
    if m < 1:
        raise ValueError("m ≥ 1")
    v = fourbar_chain_values(m)
    v.update(values or {})
    spec: Dict[str, tuple] = {"r0": (v["r0"], "len")}
    for k in range(1, m + 1):
        spec[f"f{k}"] = (v[f"f{k}"], "len")
        spec[f"c{k}"] = (v[f"c{k}"], "len")
        spec[f"r{k}"] = (v[f"r{k}"], "len")
        if k < m:
            spec[f"s{k}"] = (v[f"s{k}"], "len")
            spec[f"psi{k}"] = (v[f"psi{k}"], "angle")
    lines = [f"# A chain of {m} four-bar loop(s) in series (tests/literature/generate.py,",
             "# fourbar_chain): loop k+1 shares the ternary rocker k and the ground with loop k.",
             "# Sources: McCarthy & Soh, Geometric Design of Linkages (2010), ch. 3 (m = 2: the",
             "# Watt II six-bar, two four-bars in series); Tsai, Mechanism Design (2001), ch. 2.",
             "# Parameters: f_k frame of loop k (pivot spacing on the ground x axis), r0 crank,",
             "# c_k coupler k, r_k rocker k's arm to coupler k, s_k and psi_k (k < m) rocker k's",
             "# arm to coupler k+1 (polar, in rocker k's frame).",
             f"name: four-bar chain m={m}",
             f"description: {m} four-bar loops in series (each sharing a rocker with the previous).",
             ]
    _params(lines, spec)
    links = ["ground", "crank"] + [f"{kind}{k}" for k in range(1, m + 1)
                                   for kind in ("coupler", "rocker")]
    lines.append("links: [" + ", ".join(links) + "]")
    lines.append("base: ground")
    lines.append("joints:")
    lines.append("  - {name: A0, type: R, links: [crank, ground], points: [[0, 0], [0, 0]]}")
    for k in range(1, m + 1):
        prev = "crank" if k == 1 else f"rocker{k - 1}"
        if k == 1:
            xk = "[r0, 0]"
        else:
            xk = f'["s{k - 1}*cos(psi{k - 1})", "s{k - 1}*sin(psi{k - 1})"]'
        pk = " + ".join(f"f{i}" for i in range(1, k + 1))
        pk = f'"{pk}"' if k > 1 else pk
        lines.append(f"  - {{name: X{k}, type: R, links: [coupler{k}, {prev}], "
                     f"points: [[0, 0], {xk}]}}")
        lines.append(f"  - {{name: Y{k}, type: R, links: [coupler{k}, rocker{k}], "
                     f"points: [[c{k}, 0], [r{k}, 0]]}}")
        lines.append(f"  - {{name: P{k}, type: R, links: [rocker{k}, ground], "
                     f"points: [[0, 0], [{pk}, 0]]}}")
    return "\n".join(lines) + "\n"


def fourbar_chain_loops(m: int) -> List[List[str]]:
    """The joints of each loop of `fourbar_chain(m)`, loop 1 first."""
    return [[("A0" if k == 1 else f"P{k - 1}"), f"X{k}", f"Y{k}", f"P{k}"]
            for k in range(1, m + 1)]


def fourbar_chain_components(m: int) -> List[List[str]]:
    """The expected codimension-1 supports: unions of consecutive loops (m(m+1)/2)."""
    loops = fourbar_chain_loops(m)
    out = []
    for i in range(m):
        for j in range(i, m):
            s: List[str] = []
            for L in loops[i:j + 1]:
                s += [x for x in L if x not in s]
            out.append(s)
    return out


# ------------------------------------------------------------------- bent 6R loops

BENT_ORDER = (1, 2, 3, 4, 5, 0)  # which links are bent first


def bent_6r_values(r: int) -> Dict[str, float]:
    """The default design of `bent_6r(r)`: ground l0 = 3.36, links 1.09..1.93, bends
    0.45..0.85; for every r, no signed sum of the effective lengths is within 0.2 L of
    zero (L the RMS of the length parameters)."""
    v = {"l0": 3.36, "l1": 1.74, "l2": 1.37, "l3": 1.93, "l4": 1.09, "l5": 1.54}
    h = {0: 0.45, 1: 0.45, 2: 0.75, 3: 0.51, 4: 0.57, 5: 0.85}
    for i in BENT_ORDER[:r]:
        v[f"h{i}"] = h[i]
    return v


def bent_6r(r: int, values: Optional[Dict[str, float]] = None) -> str:
    """A single 6R loop (ground link0 and link1..link5, 3 dof) with r of its 6 links bent.

    Joint Jk joins link k and link k+1 (link 6 = link0 = ground). Link k carries J(k−1) at
    its origin and Jk at (lk, 0) when straight, at (lk, hk) when bent (hk symbolic); the
    ground carries J5 at the origin and J0 at (l0, 0) or (l0, h0). The bent links are the
    first r of links 1, 2, 3, 4, 5, 0 (r = 6: all). The link's effective length is
    sqrt(lk² + hk²); the only component is the loop flattened (all six joints collinear):
    Σ ± sqrt(lk² + hk²) = 0 (`facts.bent_6r_condition`).
    """
    if not 0 <= r <= 6:
        raise ValueError("0 ≤ r ≤ 6")
    v = bent_6r_values(r)
    v.update(values or {})
    bent = set(BENT_ORDER[:r])
    spec: Dict[str, tuple] = {}
    for k in range(6):
        spec[f"l{k}"] = (v[f"l{k}"], "len")
        if k in bent:
            spec[f"h{k}"] = (v[f"h{k}"], "len")
    lines = [f"# A 6R loop with {r} bent link(s) (tests/literature/generate.py, bent_6r).",
             "# Source: the closed nR chain of the paper's ref. [1] and Gibson et al. (Grashof-type",
             "# conditions of nR loops: the loop flattened, sum of +-lengths zero); Hunt,",
             "# Kinematic Geometry of Mechanisms (1978), ch. 4 (mobility of closed chains).",
             "# Link k: J(k-1) at (0, 0), Jk at (lk, 0), or (lk, hk) when bent.",
             f"name: bent 6R loop r={r}",
             f"description: Closed 6R chain, {r} of 6 links bent (arms (lk, hk)).",
             ]
    _params(lines, spec)
    lines.append("links: [ground, link1, link2, link3, link4, link5]")
    lines.append("base: ground")
    lines.append("joints:")

    def end(k):
        return f"[l{k}, h{k}]" if k in bent else f"[l{k}, 0]"

    names = ["ground", "link1", "link2", "link3", "link4", "link5"]
    for k in range(5):  # Jk between link k and link k+1
        lines.append(f"  - {{name: J{k}, type: R, links: [{names[k + 1]}, {names[k]}], "
                     f"points: [[0, 0], {end(k)}]}}")
    lines.append(f"  - {{name: J5, type: R, links: [ground, link5], points: [[0, 0], {end(5)}]}}")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------ Watt I: rest cannot close

WATT1_REST_CANNOT_CLOSE = {
    # four-bar ON the loop-1 factor g + l1 - b - c = 0 (3 + 1 = 2.5 + 1.5): a change point
    "g": 3.0, "l1": 1.0, "b": 2.5, "c": 1.5,
    # dyad: at the only flattened configuration (angle BEO = pi) |P Q| = 1.961 > l3 + l4
    "p": 1.1, "kappa": 0.9, "q": 0.9, "omega": 0.5, "l3": 1.0, "l4": 0.7,
}


def watt1_rest_cannot_close() -> str:
    """`watt1.yaml` with a design ON the loop-1 factor g + l1 − b − c = 0 whose dyad cannot
    close at the loop's only flattened configuration (B = (−l1, 0), E = (b − l1, 0) on the
    frame line between B and O, angle BEO = π): there |P Q|² = p² + q² + 2pq cos(κ − ω), i.e.
    |P Q| = 1.961 > l3 + l4 = 1.7, so that singular configuration is not in the C-space. The
    design assembles elsewhere (|P Q| ≤ 1.7 for angle BEO far from π) and is REGULAR: the
    loop factor is necessary, not sufficient (issue 9, item 1)."""
    text = (HERE / "watt1.yaml").read_text()
    import re

    for k, v in WATT1_REST_CANNOT_CLOSE.items():
        text, n = re.subn(r"(\n  %s: \{[^}]*value: )[-0-9.]+" % k, r"\g<1>%s" % _num(v), text)
        assert n == 1, k
    header = ("# Watt I on the loop-1 factor g + l1 - b - c = 0 (3 + 1 = 2.5 + 1.5) whose dyad\n"
              "# J4-J5-J6 cannot close at the only flattened configuration (|J4 J6| = 1.961 >\n"
              "# l3 + l4 = 1.7): a REGULAR design on a loop factor (generate.py).\n")
    text = text.replace("name: Watt I six-bar", "name: Watt I six-bar (rest cannot close)")
    return header + text


# ------------------------------------------------------------------- Barker four-bar


def fourbar(a: float = 1.0, b: float = 3.5, c: float = 2.5, d: float = 3.0) -> str:
    """The planar 4R four-bar with Barker's letters: frame d (pivots A0 = (0, 0), D0 = (d, 0)),
    input a (about A0), coupler b, output c (about D0). J0's relative angle is the input
    angle and J3's the output angle, both measured from the frame line directed from A0 to
    D0 (the convention of Barker 1985 and issue 10)."""
    return f"""# Planar four-bar with Barker's letters (C. R. Barker, "A complete classification of planar
# four-bar linkages", Mech. Mach. Theory 20(6), 1985; McCarthy & Soh 2010, ch. 3):
# frame d, input a, coupler b, output c; T1 = b + d - a - c, T2 = c + d - a - b,
# T3 = b + c - a - d. Input angle = theta_input, output angle = theta_output, both from
# the frame line A0 -> D0.
name: four-bar (Barker)
description: Planar 4R four-bar, frame d, input a, coupler b, output c.
parameters:
  a: {{positive: true, value: {_num(a)}}}
  b: {{positive: true, value: {_num(b)}}}
  c: {{positive: true, value: {_num(c)}}}
  d: {{positive: true, value: {_num(d)}}}
links: [ground, input, coupler, output]
base: ground
joints:
  - {{name: J0, type: R, links: [input, ground], points: [[0, 0], [0, 0]]}}
  - {{name: J1, type: R, links: [coupler, input], points: [[0, 0], [a, 0]]}}
  - {{name: J2, type: R, links: [coupler, output], points: [[b, 0], [c, 0]]}}
  - {{name: J3, type: R, links: [output, ground], points: [[0, 0], [d, 0]]}}
"""


if __name__ == "__main__":  # print one family: python generate.py chain 3 | bent 4 | watt1
    import sys

    kind = sys.argv[1] if len(sys.argv) > 1 else "chain"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    print({"chain": lambda: fourbar_chain(n), "bent": lambda: bent_6r(n),
           "watt1": watt1_rest_cannot_close, "fourbar": fourbar}[kind](), end="")
