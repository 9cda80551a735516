"""Facts about the literature mechanisms, as data and closed forms tests can use.

Everything here was derived by hand (statics of the self-stress: a link with two loaded R
joints is a two-force member, a P joint transmits a force perpendicular to its slide with
any line of action, three forces on a link balance only when concurrent) and then
VERIFIED NUMERICALLY by the independent oracle (tests/oracle/oracle.py), never by kcm's
symbolic results. How each fact is verified is stated with it; the checks are in
tests/literature/test_literature.py (and tests/oracle/test_oracle.py).

- `COMPONENTS[file]`: every joint set that can carry a self-stress (graph counting:
  `oracle.candidate_supports`), with the codimension in design space of the designs that
  have a self-stress exactly on it. Verified: `oracle.construct_singular_design` finds a
  design with λ exactly on the support, and `oracle.component_codimension` at it gives
  `codim`; along random lines, every singular design the oracle finds has one of the
  codimension-1 supports (none of codimension ≥ 2: a line misses those).
- Closed forms of components (`watt1_all`, `watt2_all`, loop factors, the platform
  forward-kinematics discriminants `*_all_legs`, `prr_all_legs_closed_form`): verified to
  vanish at constructed designs, to be non-zero at the file designs, and (for Watt I/II
  and the 3-PRR) to give oracle-singular designs when solved for one parameter.
- `BARKER`: Barker's four-bar classification, typed from the literature; verified by
  C-space tracing (`oracle.trace_cspace`) on sample designs of every class.

Naming of the six-bars follows McCarthy & Soh (2010): Watt I = frame binary (four-bar with a
dyad between coupler and output), Watt II = frame ternary (two four-bars in series),
Stephenson I/II/III = frame the binary joining both ternaries / a binary of the five-loop /
ternary. Issue 9's "Watt I" both-dyads formula, with ground distances g1, g2 and arms a, c,
is in this naming the WATT II's (`watt2_all`, exactly its shape); our Watt I has the same
shape with other lengths (`watt1_all`), both generalised to any angle offset γ.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import product
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

try:
    from . import fk  # type: ignore
except ImportError:  # pragma: no cover
    import fk  # type: ignore

Design = Dict[str, float]


@dataclass(frozen=True)
class Component:
    """A joint set that carries a self-stress at some designs."""

    id: str
    support: Tuple[str, ...]
    codim: int  # codimension in design space of the designs with a self-stress on it
    reading: str  # the geometry of the singular configuration, one sentence
    region: Optional[str] = None  # for a loop: what the rest of the mechanism must do
    closed_form: Optional[str] = None  # the name of the function in this module


J = lambda *names: tuple(names)  # noqa: E731

_WATT1 = [
    Component("loop1", J("J0", "J1", "J2", "J3"), 1,
              "the four-bar A0-B-E-O flattened: A0, B, E, O collinear",
              "the dyad J4-J5-J6 closes at that configuration: |l3 - l4| <= |P Q| <= l3 + l4 "
              "with |P Q|^2 = p^2 + q^2 - 2pq cos(beta + kappa - omega), beta = angle BEO in "
              "{0, pi} (watt1_loop1)", "watt1_loop1"),
    Component("loop2", J("J2", "J4", "J5", "J6"), 1,
              "the floating four-bar E-P-M-Q (coupler, dyad, output) flattened: E, P, M, Q "
              "collinear",
              "the four-bar closes at that relative angle of coupler and output: |g - l1| "
              "<= |B O| <= g + l1 with |B O|^2 = b^2 + c^2 - 2bc cos(angle BEO), angle BEO = "
              "angle PEQ - kappa + omega, angle PEQ in {0, pi} (watt1_loop2)", "watt1_loop2"),
    Component("outer", J("J0", "J1", "J3", "J4", "J5", "J6"), 3,
              "A0, B, P, M, Q, O all on the frame line (J2 unloaded)"),
    Component("all", J("J0", "J1", "J2", "J3", "J4", "J5", "J6"), 1,
              "the input crank in line with the frame (its line through O) and the dyad "
              "P-M-Q straight or folded; coupler and output balanced by the crank line, "
              "the dyad line and the force at E (all concurrent)",
              None, "watt1_all"),
]

_WATT2 = [
    Component("loop1", J("J0", "J1", "J2", "J3"), 1,
              "the four-bar O-A0-B-A flattened: O, A0, B, A collinear",
              "loop 2 closes at that rocker angle: |l3 - l4| <= |C C0| <= l3 + l4 "
              "(watt2_loop1)", "watt2_loop1"),
    Component("loop2", J("J3", "J4", "J5", "J6"), 1,
              "the four-bar O-C-D-C0 flattened: O, C, D, C0 collinear",
              "loop 1 closes at that rocker angle: |l1 - l2| <= |A0 A| <= l1 + l2 "
              "(watt2_loop2)", "watt2_loop2"),
    Component("outer", J("J0", "J1", "J2", "J4", "J5", "J6"), 3,
              "A0, B, A, C, D, C0 collinear, the rocker a two-force member between A and C "
              "(J3 unloaded)"),
    Component("all", J("J0", "J1", "J2", "J3", "J4", "J5", "J6"), 1,
              "both dyads A0-B-A and C-D-C0 straight or folded, the rocker balanced by the "
              "two dyad lines and its pivot force (concurrent)", None, "watt2_all"),
]

_STEPHENSON1 = [
    Component("loop1", J("J0", "J1", "J2", "J3"), 1,
              "the four-bar A0-B-C-C0 flattened: A0, B, C, C0 collinear",
              "the dyad J4-J5-J6 closes at that configuration", "fourbar_loop"),
    Component("frame5", J("J0", "J3", "J4", "J5", "J6"), 2,
              "A0, P, M, Q, C0 collinear (the input and output two-force members)"),
    Component("float5", J("J1", "J2", "J4", "J5", "J6"), 2,
              "B, C, Q, M, P collinear (the floating five-loop flattened)"),
    Component("all", J("J0", "J1", "J2", "J3", "J4", "J5", "J6"), 1,
              "the dyad P-M-Q straight or folded and its line, the coupler line B-C and the "
              "frame line A0-C0 concurrent"),
]

_STEPHENSON2 = [
    Component("float4", J("J1", "J2", "J3", "J4"), 1,
              "the floating four-loop tern1-link1-tern2-link2 flattened: B, C, Q, P "
              "collinear", "the rest closes: with tern1 and tern2 then rigid, the crank "
              "D0-D reaches D: | |A0 D| - l3 | <= g <= |A0 D| + l3", "stephenson2_float4"),
    Component("five_a", J("J0", "J1", "J2", "J5", "J6"), 2,
              "A0, B, C, D, D0 collinear"),
    Component("five_b", J("J0", "J3", "J4", "J5", "J6"), 2,
              "A0, P, Q, D, D0 collinear"),
    Component("all", J("J0", "J1", "J2", "J3", "J4", "J5", "J6"), 1,
              "the crank line D0-D through A0, and the lines of link1, link2 and the crank "
              "concurrent"),
]

_STEPHENSON3 = [
    Component("loop1", J("J0", "J1", "J2", "J3"), 1,
              "the four-bar A0-B-C-C0 flattened: A0, B, C, C0 collinear",
              "the dyad J4-J5-J6 closes at that configuration", "fourbar_loop"),
    Component("five_in", J("J0", "J1", "J4", "J5", "J6"), 2,
              "A0, B, P, M, E0 collinear"),
    Component("five_out", J("J2", "J3", "J4", "J5", "J6"), 2,
              "C0, C, P, M, E0 collinear"),
    Component("all", J("J0", "J1", "J2", "J3", "J4", "J5", "J6"), 1,
              "the dyad P-M-E0 straight or folded, and the input line, the output line and the "
              "dyad line concurrent (the coupler balanced)"),
]


def _platform(kind: str) -> List[Component]:
    legs = {1: ("J1", "J4", "J7"), 2: ("J2", "J5", "J8"), 3: ("J3", "J6", "J9")}
    two = {"rrr": (1, "the two legs and the platform side flattened: Bi, J(i+3), Pi, Pj, "
                      "J(j+3), Bj collinear",
                   "the third leg closes at that platform pose (|l_k - l_k+3| <= |Bk Pk| <= "
                   "l_k + l_k+3)"),
           "rpr": (1, "the R joints Bi, Pi, Pj, Bj collinear on a line perpendicular to both "
                      "slides (both legs at their extremes)",
                   "the third leg reaches (|Bk Pk| >= its extreme length)"),
           "prr": (2, "the two guides parallel and both rods along their common normal, with "
                      "the platform side on it: |guide distance| = +-li +-lj +-|Pi Pj|", None),
           "prp": (3, "both legs' platform lines parallel to their guides, the guides "
                      "parallel to each other and the platform lines' spacing matching the "
                      "guides'", None)}[kind]
    alls = {"rrr": (1, "each leg straight or folded (|Bi Pi| = li +- l(i+3)) and the three "
                       "leg lines concurrent: the platform held by the three legs at their "
                       "extreme reach has a double assembly", "rrr_all_legs"),
            "rpr": (1, "each leg at its extreme (Bi Pi perpendicular to its slide, |Bi Pi| = "
                       "|di +- d(i+3)|) and the three leg lines concurrent: a double assembly "
                       "of the platform held at those distances", "rpr_all_legs"),
            "prr": (1, "each rod perpendicular to its guide (the anchor at distance li from "
                       "the guide line) and the three rod lines concurrent: a double assembly "
                       "A^2 + B^2 = C^2 of the platform held on the three offset lines",
                    "prr_all_legs"),
            "prp": (3, "every platform line parallel to its guide at once (nu_i - mu_i equal "
                       "mod pi for the three legs) and the spacings compatible", None)}[kind]
    out = []
    for i, j, k in ((1, 2, 3), (1, 3, 2), (2, 3, 1)):
        s = tuple(sorted(legs[i] + legs[j], key=lambda x: int(x[1:])))
        out.append(Component(f"legs{i}{j}", s, two[0], two[1], two[2]))
    out.append(Component("all_legs", tuple(f"J{n}" for n in range(1, 10)), alls[0], alls[1],
                         None, alls[2]))
    return out


COMPONENTS: Dict[str, List[Component]] = {
    "watt1.yaml": _WATT1,
    "watt2.yaml": _WATT2,
    "stephenson1.yaml": _STEPHENSON1,
    "stephenson2.yaml": _STEPHENSON2,
    "stephenson3.yaml": _STEPHENSON3,
    "3rrr_general.yaml": _platform("rrr"),
    "3rpr_general.yaml": _platform("rpr"),
    "3prr.yaml": _platform("prr"),
    "3prp.yaml": _platform("prp"),
}

# Where constructing a design on a component needs a start other than the file's design
# (its nearest such designs are far), the start used by the tests.
CONSTRUCTION_STARTS: Dict[Tuple[str, str], Design] = {
    ("3prp.yaml", "legs12"): {"nu2": 0.3 + math.pi, "mu2": 1.0},
    ("3prp.yaml", "legs13"): {"nu3": 0.3 + math.pi, "mu3": 1.0},
    ("3prp.yaml", "all_legs"): {"mu1": 0.3 + 0.6, "mu2": 2.0 + 0.6, "mu3": -0.9 + 0.6},
    # the platform placed at X = (1, 1), φ = 0 has |Bi Pi| = 1.41, 1.56, 1.34: offsets with
    # di + d(i+3) equal to those put every leg at its extreme there
    ("3rpr_general.yaml", "all_legs"): {"d1": 0.8, "d4": 0.61, "d2": 0.9, "d5": 0.66,
                                         "d3": 0.7, "d6": 0.64},
}


def codim1(file: str) -> List[Component]:
    return [c for c in COMPONENTS[file] if c.codim == 1]


# ------------------------------------------------------------------- helpers


def _rel(value: float, *terms: float) -> float:
    """|value| relative to the size of its terms."""
    return abs(value) / max(sum(abs(t) for t in terms), 1e-300)


def pm_sums(first: float, rest: Sequence[float]) -> List[Tuple[Tuple[int, ...], float]]:
    """first + Σ ±rest_i, for every sign choice: [(signs, value)]."""
    return [(s, first + float(np.dot(s, rest))) for s in product((1, -1), repeat=len(rest))]


def min_pm_sum(first: float, rest: Sequence[float]) -> float:
    """min over signs of |first ± rest...| relative to first + Σ|rest|: 0 on the factor."""
    scale = abs(first) + sum(abs(r) for r in rest)
    return min(abs(v) for _, v in pm_sums(first, rest)) / scale


def ellipse_condition(X: float, Y: float, gamma: float) -> float:
    """X² + Y² − 2XY cos γ − sin²γ: zero iff X = cos ψ, Y = cos(ψ + γ) for some ψ."""
    return X * X + Y * Y - 2 * X * Y * math.cos(gamma) - math.sin(gamma) ** 2


def two_triangle_condition(g1, a, s1, g2, c, s2, gamma) -> float:
    """The both-dyads polynomial, issue 9's shape generalised to an offset γ:

        c²g2²(g1² + a² − s1²)² + a²g1²(g2² + c² − s2²)²
          − 2 a c g1 g2 (g1² + a² − s1²)(g2² + c² − s2²) cos γ − 4a²c²g1²g2² sin²γ = 0

    (issue 9's formula is γ = ±π/2): two triangles (g1, a, s1) and (g2, c, s2) whose angles
    between g1, a and between g2, c differ by γ. Returned relative to its largest term."""
    u = g1 * g1 + a * a - s1 * s1
    w = g2 * g2 + c * c - s2 * s2
    t = [c * c * g2 * g2 * u * u, a * a * g1 * g1 * w * w,
         -2 * a * c * g1 * g2 * u * w * math.cos(gamma),
         -4 * a * a * c * c * g1 * g1 * g2 * g2 * math.sin(gamma) ** 2]
    return sum(t) / max(max(abs(x) for x in t), 1e-300)


# ---------------------------------------------------------------- Watt I (frame binary)


def watt1_loop1(d: Design) -> List[Dict]:
    """Loop 1 of watt1.yaml: for each factor g + σ3 c − σ1 l1 − σ2 b of the four-bar, its
    relative value, the dyad distance |P Q| at its (only) flattened configuration and
    whether the dyad closes there (the region). The design is singular through loop 1 iff
    some entry has value 0 and closes."""
    out = []
    for s1, s2, s3 in product((1, -1), repeat=3):
        v = d["g"] + s3 * d["c"] - s1 * d["l1"] - s2 * d["b"]
        beta = 0.0 if s2 == s3 else math.pi  # angle BEO at the flattened configuration
        pq = math.sqrt(max(d["p"] ** 2 + d["q"] ** 2 - 2 * d["p"] * d["q"]
                           * math.cos(beta + d["kappa"] - d["omega"]), 0.0))
        lo, hi = abs(d["l3"] - d["l4"]), d["l3"] + d["l4"]
        out.append({"signs": (s1, s2, s3), "value": _rel(v, d["g"], d["c"], d["l1"], d["b"]),
                    "pq": pq, "closes": lo <= pq <= hi, "reach": (lo, hi)})
    return out


def watt1_loop2(d: Design) -> List[Dict]:
    """Loop 2 (floating four-bar E-P-M-Q): factors p + σ... with |B O| at the flattened
    relative angle and whether the four-bar closes there."""
    out = []
    for s1, s2, s3 in product((1, -1), repeat=3):
        # P, M, Q on a line through E: P = E + p u, M = P + s1 l3 u, Q = M + s2 l4 u = E + s3 q u
        v = d["p"] + s1 * d["l3"] + s2 * d["l4"] - s3 * d["q"]
        pe_q = 0.0 if s3 == 1 else math.pi  # angle PEQ
        bEo = pe_q - d["kappa"] + d["omega"]
        bo = math.sqrt(max(d["b"] ** 2 + d["c"] ** 2 - 2 * d["b"] * d["c"] * math.cos(bEo), 0.0))
        lo, hi = abs(d["g"] - d["l1"]), d["g"] + d["l1"]
        out.append({"signs": (s1, s2, s3),
                    "value": _rel(v, d["p"], d["l3"], d["l4"], d["q"]),
                    "bo": bo, "closes": lo <= bo <= hi, "reach": (lo, hi)})
    return out


def watt1_all(d: Design) -> float:
    """The both-loops component of watt1.yaml, min over the sign choices of
    `two_triangle_condition`: triangle (b, c, s1) at E with s1 = |B O| = g ± l1 (the crank
    in line with the frame), triangle (p, q, s2) at E with s2 = l3 ± l4 (the dyad straight
    or folded), offset γ = κ − ω. In issue 9's letters: g1 = b, a = c, g2 = p, c = q."""
    vals = []
    for s1 in (d["g"] + d["l1"], abs(d["g"] - d["l1"])):
        for s2 in (d["l3"] + d["l4"], abs(d["l3"] - d["l4"])):
            vals.append(abs(two_triangle_condition(d["b"], d["c"], s1, d["p"], d["q"], s2,
                                                   d["kappa"] - d["omega"])))
    return min(vals)


# --------------------------------------------------------------- Watt II (frame ternary)


def _watt2_C(d: Design, phi: float):
    C = (d["c"] * math.cos(phi + d["zeta"]), d["c"] * math.sin(phi + d["zeta"]))
    C0 = (d["g2"] * math.cos(d["eta"]), d["g2"] * math.sin(d["eta"]))
    return math.hypot(C[0] - C0[0], C[1] - C0[1])


def watt2_loop1(d: Design) -> List[Dict]:
    """Loop 1 of watt2.yaml: factors g1 + σ1 l1 + σ2 l2 − σ3 a (A on the frame line at
    σ3 a), the rocker angle φ ∈ {0, π}, |C C0| there and whether loop 2 closes."""
    out = []
    for s1, s2, s3 in product((1, -1), repeat=3):
        v = d["g1"] + s1 * d["l1"] + s2 * d["l2"] - s3 * d["a"]
        phi = 0.0 if s3 == 1 else math.pi
        cc = _watt2_C(d, phi)
        lo, hi = abs(d["l3"] - d["l4"]), d["l3"] + d["l4"]
        out.append({"signs": (s1, s2, s3), "value": _rel(v, d["g1"], d["l1"], d["l2"], d["a"]),
                    "cc0": cc, "closes": lo <= cc <= hi, "reach": (lo, hi)})
    return out


def watt2_loop2(d: Design) -> List[Dict]:
    """Loop 2: factors g2 − σ3 c + ... with C on the line O C0 (φ + ζ = η or η + π), |A0 A|
    there and whether loop 1 closes."""
    out = []
    for s1, s2, s3 in product((1, -1), repeat=3):
        v = d["g2"] + s1 * d["l4"] + s2 * d["l3"] - s3 * d["c"]
        phi = d["eta"] - d["zeta"] + (0.0 if s3 == 1 else math.pi)
        aa = math.sqrt(max(d["a"] ** 2 + d["g1"] ** 2 - 2 * d["a"] * d["g1"] * math.cos(phi), 0.0))
        lo, hi = abs(d["l1"] - d["l2"]), d["l1"] + d["l2"]
        out.append({"signs": (s1, s2, s3), "value": _rel(v, d["g2"], d["l3"], d["l4"], d["c"]),
                    "aa0": aa, "closes": lo <= aa <= hi, "reach": (lo, hi)})
    return out


def watt2_all(d: Design) -> float:
    """The both-dyads component of watt2.yaml — issue 9's formula, letters as there:
    g1 = |O A0|, a = |O A|, s1 = |A0 A| = l1 ± l2; g2 = |O C0|, c = |O C|, s2 = |C0 C| =
    l3 ± l4; γ = ζ − η the offset between the two angles at O (issue 9's formula is
    γ = ±π/2). Min over the sign choices of `two_triangle_condition`."""
    vals = []
    for s1 in (d["l1"] + d["l2"], abs(d["l1"] - d["l2"])):
        for s2 in (d["l3"] + d["l4"], abs(d["l3"] - d["l4"])):
            vals.append(abs(two_triangle_condition(d["g1"], d["a"], s1, d["g2"], d["c"], s2,
                                                   d["zeta"] - d["eta"])))
    return min(vals)


# ----------------------------------------------------------------- Stephenson loops


def fourbar_loop(d: Design, frame: str, links: Sequence[str]) -> float:
    """A four-bar loop factor: min over signs of |frame ± links| (relative)."""
    return min_pm_sum(d[frame], [d[n] for n in links])


LOOP_FACTORS = {
    # file: {component: (first, rest...)}: the loop's ± sum (lengths by expression)
    "watt1.yaml": {"loop1": ("g", "l1", "b", "c"), "loop2": ("p", "l3", "l4", "q")},
    "watt2.yaml": {"loop1": ("g1", "l1", "l2", "a"), "loop2": ("g2", "c", "l3", "l4")},
    "stephenson1.yaml": {"loop1": ("g", "l1", "l2", "c")},
    "stephenson3.yaml": {"loop1": ("g", "l1", "b", "c")},
}


def stephenson2_float4(d: Design) -> List[Dict]:
    """The floating four-loop of stephenson2.yaml (B, C, Q, P collinear): factors
    |B P| = σa l1 + σb h + σc l2, and the region: with tern1 and tern2 then rigid, the
    crank reaches D, | |A0 D| − l3 | ≤ g ≤ |A0 D| + l3."""
    B = np.array([d["b"], 0.0])
    P = np.array([d["p"] * math.cos(d["kappa"]), d["p"] * math.sin(d["kappa"])])
    bp = float(np.linalg.norm(P - B))
    u = (P - B) / bp
    out = []
    for sa, sb, sc in product((1, -1), repeat=3):
        v = bp - (sa * d["l1"] + sb * d["h"] + sc * d["l2"])
        C = B + sa * d["l1"] * u
        ex = sb * u  # tern2's x axis, in tern1's frame
        ey = np.array([-ex[1], ex[0]])
        D = C + d["e"] * (math.cos(d["omega"]) * ex + math.sin(d["omega"]) * ey)
        a0d = float(np.linalg.norm(D))
        out.append({"signs": (sa, sb, sc), "value": _rel(v, bp, d["l1"], d["h"], d["l2"]),
                    "a0d": a0d, "closes": abs(a0d - d["l3"]) <= d["g"] <= a0d + d["l3"]})
    return out


# ----------------------------------------------------------------- platforms


def _platform_anchors(d: Design):
    return [(0.0, 0.0), (d["a2x"], 0.0), (d["a3x"], d["a3y"])]


def _anchors(d: Design):
    B = [(0.0, 0.0), (d["b2x"], 0.0), (d["b3x"], d["b3y"])]
    return B, _platform_anchors(d)


def rrr_all_legs(d: Design) -> float:
    """3rrr_general.yaml, all legs: min over the 8 choices e_i ∈ {l_i + l_(i+3),
    |l_i − l_(i+3)|} of the double-real-root measure of the forward-kinematics polynomial
    of the platform held at |B_i P_i| = e_i (`fk.distance_fk_polynomial`). 0 on the
    component."""
    B, P = _anchors(d)
    l = [d["l1"], d["l2"], d["l3"]]
    L = [d["l4"], d["l5"], d["l6"]]
    short = [abs(x - y) for x, y in zip(l, L)]
    long_ = [x + y for x, y in zip(l, L)]
    return min(fk.double_root_measure(fk.distance_fk_polynomial(B, P, e))
               for e in fk.sign_choices(short, long_))


def rpr_all_legs(d: Design) -> float:
    """3rpr_general.yaml, all legs: the same with the extreme lengths e_i ∈
    {|d_i + d_(i+3)|, |d_i − d_(i+3)|} (B_i P_i perpendicular to the slide)."""
    B, P = _anchors(d)
    a = [d["d1"], d["d2"], d["d3"]]
    b = [d["d4"], d["d5"], d["d6"]]
    return min(fk.double_root_measure(fk.distance_fk_polynomial(B, P, e))
               for e in fk.sign_choices([abs(x - y) for x, y in zip(a, b)],
                                        [abs(x + y) for x, y in zip(a, b)]))


def _prr_lines(d: Design):
    G = [(0.0, 0.0), (d["g2x"], 0.0), (d["g3x"], d["g3y"])]
    nus = [d["nu1"], d["nu2"], d["nu3"]]
    n = [(-math.sin(v), math.cos(v)) for v in nus]  # unit normals of the guides
    h0 = [n[i][0] * G[i][0] + n[i][1] * G[i][1] for i in range(3)]
    return n, h0


def prr_all_legs_closed_form(d: Design) -> float:
    """3prr.yaml, all legs, explicit: the platform anchors on the lines at distance l_i from
    the guides, n_i·(X + R(φ)p_i) = n_i·G_i ± l_i, have a double assembly iff
    A² + B² − C² = 0 (`fk.line_fk_closed_form`; A, B, C linear in the design's anchors and
    offsets). Min over the 8 sign choices, relative to A² + B² + C²."""
    n, h0 = _prr_lines(d)
    P = _platform_anchors(d)
    l = [d["l1"], d["l2"], d["l3"]]
    best = np.inf
    for s in product((1, -1), repeat=3):
        h = [h0[i] + s[i] * l[i] for i in range(3)]
        v = fk.line_fk_closed_form(n, P, h)
        # scale: the same expression with every term made positive
        cr = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
        w = [cr(n[1], n[2]), cr(n[2], n[0]), cr(n[0], n[1])]
        A = sum(abs(w[i]) * math.hypot(*P[i]) for i in range(3))
        C = sum(abs(w[i] * h[i]) for i in range(3))
        best = min(best, abs(v) / max(2 * A * A + C * C, 1e-300))
    return best


def prr_all_legs(d: Design) -> float:
    """The same through the polynomial: min double-root measure of `fk.line_fk_polynomial`."""
    n, h0 = _prr_lines(d)
    P = _platform_anchors(d)
    l = [d["l1"], d["l2"], d["l3"]]
    return min(fk.double_root_measure(fk.line_fk_polynomial(
        n, P, [h0[i] + s[i] * l[i] for i in range(3)])) for s in product((1, -1), repeat=3))


def rrr_two_legs(d: Design, i: int, j: int) -> float:
    """3rrr_general.yaml, legs i and j flattened: min |±|Bi Bj| ± li ± l(i+3) ± |Pi Pj| ±
    lj ± l(j+3)| (relative). (The region — the third leg closing — is not included.)"""
    B, P = _anchors(d)
    bb = math.dist(B[i - 1], B[j - 1])
    pp = math.dist(P[i - 1], P[j - 1])
    return min_pm_sum(bb, [d[f"l{i}"], d[f"l{i + 3}"], pp, d[f"l{j}"], d[f"l{j + 3}"]])


def rrr_two_legs_region(d: Design, i: int, j: int) -> List[Dict]:
    """3rrr_general.yaml, legs i and j flattened: for every sign choice of
    |Bi Bj| = ei li + ei' l(i+3) + ea |Pi Pj| + ej' l(j+3) + ej lj (all along the line
    Bi → Bj), the factor's relative value, the platform pose there (Pi on the line, the
    side Pi Pj along it) and whether the third leg k closes: |l_k − l_k+3| ≤ |Bk Pk| ≤
    l_k + l_k+3 (the region of the component)."""
    B, P = _anchors(d)
    B = [np.asarray(b, float) for b in B]
    P = [np.asarray(q, float) for q in P]
    i0, j0 = i - 1, j - 1
    k0 = 3 - i0 - j0
    bb = float(np.linalg.norm(B[j0] - B[i0]))
    u = (B[j0] - B[i0]) / bb
    pij = P[j0] - P[i0]
    pp = float(np.linalg.norm(pij))
    out = []
    for e1, e4, ea, e5, e2 in product((1, -1), repeat=5):
        v = bb - (e1 * d[f"l{i}"] + e4 * d[f"l{i + 3}"] + ea * pp + e5 * d[f"l{j + 3}"]
                  + e2 * d[f"l{j}"])
        Pi = B[i0] + (e1 * d[f"l{i}"] + e4 * d[f"l{i + 3}"]) * u
        phi = math.atan2(ea * u[1], ea * u[0]) - math.atan2(pij[1], pij[0])
        R = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
        Pk = Pi + R @ (P[k0] - P[i0])
        dist = float(np.linalg.norm(Pk - B[k0]))
        lo = abs(d[f"l{k0 + 1}"] - d[f"l{k0 + 4}"])
        hi = d[f"l{k0 + 1}"] + d[f"l{k0 + 4}"]
        out.append({"signs": (e1, e4, ea, e5, e2),
                    "value": _rel(v, bb, d[f"l{i}"], d[f"l{i + 3}"], pp, d[f"l{j}"],
                                  d[f"l{j + 3}"]),
                    "distance": dist, "closes": lo <= dist <= hi})
    return out


def rpr_two_legs(d: Design, i: int, j: int) -> float:
    """3rpr_general.yaml, legs i and j (the paper's Eq. 19 in these coordinates):
    min |±|Bi Bj| ± |Pi Pj| ± di ± d(i+3) ± dj ± d(j+3)| (relative)."""
    B, P = _anchors(d)
    bb = math.dist(B[i - 1], B[j - 1])
    pp = math.dist(P[i - 1], P[j - 1])
    return min_pm_sum(bb, [pp, d[f"d{i}"], d[f"d{i + 3}"], d[f"d{j}"], d[f"d{j + 3}"]])


def bent_6r_condition(d: Design) -> float:
    """generate.bent_6r: min over signs of |l0' ± l1' ± ... ± l5'| (relative), lk' =
    sqrt(lk² + hk²) for a bent link, lk for a straight one."""
    e = [math.hypot(d[f"l{k}"], d.get(f"h{k}", 0.0)) for k in range(6)]
    return min_pm_sum(e[0], e[1:])


def closed_form_value(file: str, comp: Component, d: Design) -> Optional[float]:
    """The relative value of a component's closed form at a design (0 on it), or None."""
    if comp.closed_form is None:
        if file in LOOP_FACTORS and comp.id in LOOP_FACTORS[file]:
            first, *rest = LOOP_FACTORS[file][comp.id]
            return min_pm_sum(d[first], [d[r] for r in rest])
        if file == "3rrr_general.yaml" and comp.id.startswith("legs"):
            return rrr_two_legs(d, int(comp.id[4]), int(comp.id[5]))
        if file == "3rpr_general.yaml" and comp.id.startswith("legs"):
            return rpr_two_legs(d, int(comp.id[4]), int(comp.id[5]))
        return None
    f = globals()[comp.closed_form]
    if comp.closed_form == "fourbar_loop" or comp.closed_form.endswith(("loop1", "loop2")):
        first, *rest = LOOP_FACTORS[file][comp.id]
        return min_pm_sum(d[first], [d[r] for r in rest])
    if comp.closed_form == "stephenson2_float4":
        return min(e["value"] for e in f(d))
    if comp.closed_form == "prr_all_legs":
        return prr_all_legs_closed_form(d)
    return float(f(d))


# --------------------------------------------------------------- Barker's four-bars

# C. R. Barker, "A complete classification of planar four-bar linkages", Mechanism and
# Machine Theory 20(6), 535-554, 1985; J. M. McCarthy and G. S. Soh, "Geometric Design of
# Linkages", 2nd ed., 2010, sec. 3.3 (Table 3.1), as issue 10 states it: frame d, input a,
# coupler b, output c; T1 = b + d − a − c, T2 = c + d − a − b, T3 = b + c − a − d. Grashof
# (T1 T2 T3 > 0): the shortest link turns fully relative to its neighbours, two circuits;
# non-Grashof (T1 T2 T3 < 0): no link turns fully, one circuit, input and output rock
# through 0 or π (angles from the frame line A0 → D0). The walls T = 0 are the change-point
# and folding designs (singular C-space).
#
# sign (T1, T2, T3) -> name, turning joints of fourbar() (J0 input-frame, J1 input-coupler,
# J2 coupler-output, J3 output-frame), circuits, and for the non-Grashof ones the input's
# and output's rocking ranges ("0": contains 0, "pi": contains π).
BARKER = {
    (1, 1, 1): ("crank-rocker", {"J0", "J1"}, 2, None),
    (-1, -1, 1): ("crank-crank", {"J0", "J3"}, 2, None),
    (1, -1, -1): ("rocker-crank", {"J2", "J3"}, 2, None),
    (-1, 1, -1): ("Grashof double rocker", {"J1", "J2"}, 2, None),
    (-1, -1, -1): ("0-0 double rocker", set(), 1, ("0", "0")),
    (-1, 1, 1): ("pi-pi double rocker", set(), 1, ("pi", "pi")),
    (1, -1, 1): ("pi-0 double rocker", set(), 1, ("pi", "0")),
    (1, 1, -1): ("0-pi double rocker", set(), 1, ("0", "pi")),
}


def barker_signs(a: float, b: float, c: float, d: float) -> Tuple[int, int, int]:
    T = (b + d - a - c, c + d - a - b, b + c - a - d)
    return tuple(int(np.sign(t)) for t in T)  # type: ignore


def barker_class(a: float, b: float, c: float, d: float) -> str:
    s = barker_signs(a, b, c, d)
    return BARKER[s][0] if 0 not in s else "change point / fold (T = 0)"


def barker_sample(signs: Tuple[int, int, int], rng, lo: float = 0.5, hi: float = 4.0
                  ) -> Tuple[float, float, float, float]:
    """A random four-bar (a, b, c, d) in the given sign class, every |T| ≥ 5 % of the
    perimeter (rejection sampling)."""
    while True:
        a, b, c, d = rng.uniform(lo, hi, 4)
        T = (b + d - a - c, c + d - a - b, b + c - a - d)
        if max(a, b, c, d) >= (a + b + c + d) - max(a, b, c, d):
            continue  # does not assemble
        if all(np.sign(t) == s and abs(t) >= 0.05 * (a + b + c + d) for t, s in zip(T, signs)):
            return float(a), float(b), float(c), float(d)


def range_contains(lo: float, hi: float, angle: float) -> bool:
    """Does [lo, hi] contain angle modulo 2π?"""
    k = math.ceil((lo - angle) / (2 * math.pi))
    return angle + 2 * math.pi * k <= hi
