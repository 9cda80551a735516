"""The literature mechanisms and their facts (facts.py), verified by the independent oracle.

- every file (and every generated family member) loads with `kcm graph`, has its source and
  parameter meanings in a comment header, lengths `positive: true`, angles `angle: true`;
- the joint sets that can carry a self-stress (graph counting) are exactly those listed;
  a design with a self-stress exactly on each is constructed, with the listed codimension;
- the closed forms (loop factors, Watt I/II both-dyads formula, the platforms' forward-
  kinematics double assemblies, the 3-PRR's A² + B² = C²) vanish on constructed designs, do
  not vanish at the file designs, and (Watt I/II, 3-PRR) designs solved from them are
  singular by the oracle;
- Barker's four-bar classes (typed from the literature) match C-space tracing;
- the four-bar chains have m + m(m − 1)/2 codimension-1 components, the bent 6R loops
  Σ ± sqrt(lk² + hk²) = 0;
- (slow) along random lines, every singular design the oracle finds lies on a listed
  codimension-1 component (its support) and on its closed form.
"""
from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "oracle"))

import cases  # noqa: E402
import facts  # noqa: E402
import fk  # noqa: E402
import generate  # noqa: E402
import oracle as O  # noqa: E402

STATIC = sorted(p.name for p in HERE.glob("*.yaml") if not p.name.startswith("."))
GENERATED = {"chain1": generate.fourbar_chain(1), "chain3": generate.fourbar_chain(3),
             "chain8": generate.fourbar_chain(8), "bent0": generate.bent_6r(0),
             "bent4": generate.bent_6r(4), "bent6": generate.bent_6r(6),
             "watt1_rcc": generate.watt1_rest_cannot_close(), "fourbar": generate.fourbar()}
ANGLE_NAMES = re.compile(r"^(kappa|omega|eta|zeta|nu\d|mu\d|psi\d+|alpha|beta)$")
SIGNED = {"b3x", "a3x", "g3x", "d1", "d2", "d3", "d4", "d5", "d6"}  # documented signed


def _kcm():
    exe = shutil.which("kcm")
    return [exe] if exe else [sys.executable, "-c", "from kcm_cli.cli import main; main()"]


def kcm_graph_json(path: Path) -> dict:
    """`kcm graph PATH --format json`: the CLI's entry point called in-process (stdout
    captured; cheap), or as a subprocess when it does not import."""
    import contextlib
    import io

    try:
        from kcm_cli.cli import main as cli_main
    except ImportError:
        cli_main = None
    if cli_main is None:
        run = subprocess.run(_kcm() + ["graph", str(path), "--format", "json"],
                             capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, run.stderr
        return json.loads(run.stdout)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        try:
            code = cli_main(["graph", str(path), "--format", "json"])
        except SystemExit as exc:
            code = exc.code
    assert code in (0, None), buf.getvalue()
    return json.loads(buf.getvalue())


def test_static_files_are_the_listed_ones():
    assert set(STATIC) == set(facts.COMPONENTS)


@pytest.mark.parametrize("name", STATIC + sorted(GENERATED))
def test_loads_with_kcm_graph(name, tmp_path):
    path = HERE / name if name in STATIC else tmp_path / f"{name}.yaml"
    if name not in STATIC:
        path.write_text(GENERATED[name])
    g = kcm_graph_json(path)
    assert g["mobility"] >= 1
    text = path.read_text()
    assert text.lstrip().startswith("#"), "a comment header first"
    header = "\n".join(l for l in text.splitlines() if l.startswith("#"))
    assert re.search(r"McCarthy|Tsai|Merlet|Gosselin|Barker|Hunt|Bonev|paper|Norton", header)
    m = O.load(path)
    for prm in m.params:
        if ANGLE_NAMES.match(prm.name):
            assert prm.angle, (name, prm.name)
        elif prm.name not in SIGNED:
            assert prm.positive, (name, prm.name)
        if name in STATIC:  # every parameter's meaning is in the header (li, nu_i: indexed)
            base = prm.name.rstrip("0123456789")
            assert (re.search(r"\b%s\b" % prm.name, header) or (base != prm.name and re.search(
                r"\b%s(_?[ik]\b|\()" % base, header))), (name, prm.name)


def test_generated_families_shapes():
    for m in range(1, 9):
        g = O.load_text(generate.fourbar_chain(m))
        assert (len(g.mobile_links), len(g.joints), g.p - g.c) == (2 * m + 1, 3 * m + 1, 1)
        assert len(generate.fourbar_chain_components(m)) == m + m * (m - 1) // 2
    for r in range(7):
        b = O.load_text(generate.bent_6r(r))
        assert sum(p.name.startswith("h") for p in b.params) == r and b.p - b.c == 3


@pytest.mark.parametrize("name", STATIC)
def test_supports_are_the_graph_candidates(name):
    listed = {tuple(sorted(c.support)) for c in facts.COMPONENTS[name]}
    graph = {tuple(sorted(s)) for s in O.candidate_supports(cases.model(name))}
    assert listed == graph


COMPONENTS = [(n, c.id) for n in STATIC for c in facts.COMPONENTS[n]]


@pytest.mark.parametrize("name,cid", COMPONENTS, ids=[f"{n}-{c}" for n, c in COMPONENTS])
def test_component_constructed_with_its_codimension(name, cid):
    """A design with a self-stress exactly on the support exists; its codimension in
    design space is the listed one; the closed form (if any) vanishes there."""
    m = cases.model(name)
    comp = cases.component(name, cid)
    c = cases.construction(name, cid)
    assert c is not None, (name, cid)
    assert c.residual < 1e-12 and c.max_off_load() < 1e-10 and c.min_load() > 1e-3
    assert O.component_codimension(m, c) == comp.codim
    v = facts.closed_form_value(name, comp, c.design)
    if v is not None:
        assert v < 1e-8, (name, cid, v)


CLOSED = [(n, c.id) for n in STATIC for c in facts.codim1(n)
          if facts.closed_form_value(n, c, cases.file_design(n)) is not None]


@pytest.mark.parametrize("name,cid", CLOSED, ids=[f"{n}-{c}" for n, c in CLOSED])
def test_closed_form_nonzero_at_file_design(name, cid):
    v = facts.closed_form_value(name, cases.component(name, cid), cases.file_design(name))
    assert v > 1e-3, (name, cid, v)


def test_loop_regions_at_file_designs():
    """Where a loop factor nearly vanishes at a file design, its region says whether the
    rest closes (here: no loop of a file design is within 1 % of its factor)."""
    d1 = cases.file_design("watt1.yaml")
    assert min(e["value"] for e in facts.watt1_loop1(d1)) > 0.01
    assert min(e["value"] for e in facts.watt1_loop2(d1)) > 0.01
    d2 = cases.file_design("watt2.yaml")
    assert min(e["value"] for e in facts.watt2_loop1(d2)) > 0.01
    assert min(e["value"] for e in facts.watt2_loop2(d2)) > 0.01
    assert min(e["value"] for e in facts.stephenson2_float4(cases.file_design(
        "stephenson2.yaml"))) > 0.01


# ----------------------------------------------------- Watt I / II both-dyads formula


def _watt1_on_all(d, s1_long=True, psi_sign=1):
    """A watt1 design on the both-loops component, solved for l4 (dyad folded, l4 > l3):
    crank in line with the frame (|B O| = s1), angle BEO = ±acos X, then |P Q| = s2."""
    s1 = d["g"] + d["l1"] if s1_long else abs(d["g"] - d["l1"])
    X = (d["b"] ** 2 + d["c"] ** 2 - s1 ** 2) / (2 * d["b"] * d["c"])
    psi = psi_sign * math.acos(X)
    s2 = math.sqrt(d["p"] ** 2 + d["q"] ** 2
                   - 2 * d["p"] * d["q"] * math.cos(psi + d["kappa"] - d["omega"]))
    return dict(d, l4=d["l3"] + s2)


def _watt2_on_all(d, s1_long=True, psi_sign=1):
    """A watt2 design on the both-dyads component, solved for l4 (l4 > l3)."""
    s1 = d["l1"] + d["l2"] if s1_long else abs(d["l1"] - d["l2"])
    X = (d["g1"] ** 2 + d["a"] ** 2 - s1 ** 2) / (2 * d["g1"] * d["a"])
    psi = psi_sign * math.acos(X)
    s2 = math.sqrt(d["g2"] ** 2 + d["c"] ** 2
                   - 2 * d["g2"] * d["c"] * math.cos(psi + d["zeta"] - d["eta"]))
    return dict(d, l4=d["l3"] + s2)


@pytest.mark.parametrize("which", ["watt1.yaml", "watt2.yaml"])
def test_watt_formula_is_sufficient(which):
    """Designs solved from the both-dyads formula are singular (the oracle finds the
    configuration, with every joint loaded); the formula vanishes there."""
    m = cases.model(which)
    d = cases.file_design(which)
    solve, value = ((_watt1_on_all, facts.watt1_all) if which == "watt1.yaml"
                    else (_watt2_on_all, facts.watt2_all))
    for s1_long, sign in [(True, 1), (False, -1)]:
        on = solve(d, s1_long, sign)
        assert value(on) < 1e-12
        sing, ev = O.is_singular(m, on)
        assert sing, (which, s1_long, sign, ev.reason)
        assert len(ev.search.support(1e-6)) == 7


def _issue9(g1, a, s1, g2, c, s2):
    """Issue 9's formula, as typed there, relative to its largest term."""
    terms = [c ** 2 * g2 ** 2 * (g1 ** 2 + a ** 2 - s1 ** 2) ** 2,
             a ** 2 * g1 ** 2 * (g2 ** 2 + c ** 2 - s2 ** 2) ** 2,
             -4 * a ** 2 * c ** 2 * g1 ** 2 * g2 ** 2]
    return abs(sum(terms)) / max(abs(t) for t in terms)


@pytest.mark.parametrize("which", ["watt2.yaml", "watt1.yaml"])
def test_issue9_formula_exactly_at_right_angle(which):
    """Issue 9's formula c²g2²(g1² + a² − s1²)² + a²g1²(g2² + c² − s2²)² − 4a²c²g1²g2² = 0
    (the γ = π/2 case of `two_triangle_condition`) on a design constructed with the angle
    offset held at π/2: Watt II (ζ − η = π/2; g1 = |O A0|, a = |O A|, s1 = l1 ± l2, g2 =
    |O C0|, c = |O C|, s2 = l3 ± l4) and Watt I (κ − ω = π/2; g1 = b, a = c, s1 = g ± l1,
    g2 = p, c = q, s2 = l3 ± l4)."""
    m = cases.model(which)
    d = cases.file_design(which)
    if which == "watt2.yaml":
        start, fixed = dict(d, zeta=d["eta"] + math.pi / 2), ("eta", "zeta")
    else:
        start, fixed = dict(d, omega=d["kappa"] - math.pi / 2), ("kappa", "omega")
    free = [p.name for p in m.params if p.name not in fixed]
    c = O.construct_singular_design(m, [j.name for j in m.joints], design=start, free=free,
                                    seed=3, attempts=16, max_distance=3, first=True)
    assert c is not None
    e = c.design
    if which == "watt2.yaml":
        tri1 = (e["g1"], e["a"], (e["l1"] + e["l2"], abs(e["l1"] - e["l2"])))
        tri2 = (e["g2"], e["c"], (e["l3"] + e["l4"], abs(e["l3"] - e["l4"])))
    else:
        tri1 = (e["b"], e["c"], (e["g"] + e["l1"], abs(e["g"] - e["l1"])))
        tri2 = (e["p"], e["q"], (e["l3"] + e["l4"], abs(e["l3"] - e["l4"])))
    best = min(_issue9(tri1[0], tri1[1], s1, tri2[0], tri2[1], s2)
               for s1 in tri1[2] for s2 in tri2[2])
    assert best < 1e-10


# ------------------------------------------------------------------- platforms


@pytest.mark.parametrize("name,measure", [("3rrr_general.yaml", facts.rrr_all_legs),
                                          ("3rpr_general.yaml", facts.rpr_all_legs),
                                          ("3prr.yaml", facts.prr_all_legs)])
def test_all_legs_is_a_double_assembly(name, measure):
    """On a constructed all-legs design, the platform held by its three legs at their
    extreme reach has a double assembly (the forward-kinematics polynomial has a double
    real root); at the file design it has none."""
    c = cases.construction(name, "all_legs")
    assert measure(c.design) < 1e-9
    assert measure(cases.file_design(name)) > 1e-3


def test_rrr_loop_factor_singular_iff_third_leg_closes():
    """Issue 9, item 1, on the general 3-RRR: a design on a two-leg loop factor is singular
    exactly when the third leg closes at the flattened configuration (explicit region,
    facts.rrr_two_legs_region) — here one design each way."""
    m = cases.model("3rrr_general.yaml")
    designs = cases.rrr_legs12_designs()
    closing = [x for x in designs if x[2]]
    failing = [x for x in designs if not x[2]]
    assert closing and failing
    for signs, dd, closes in (closing[0], failing[0]):
        sing, ev = O.is_singular(m, dd)
        assert sing == closes, (signs, ev.reason)


@pytest.mark.slow
def test_rrr_loop_factor_region_every_sign():
    m = cases.model("3rrr_general.yaml")
    for signs, dd, closes in cases.rrr_legs12_designs():
        sing, ev = O.is_singular(m, dd)
        assert sing == closes, (signs, ev.reason)


def test_prr_closed_form_is_sufficient():
    """Solve A² + B² = C² (the 3-PRR all-legs closed form) for l3: the design is singular."""
    m = cases.model("3prr.yaml")
    d = cases.file_design("3prr.yaml")
    n, h0 = facts._prr_lines(d)
    P = facts._platform_anchors(d)
    cr = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
    w = [cr(n[1], n[2]), cr(n[2], n[0]), cr(n[0], n[1])]
    A = sum(w[i] * (n[i][0] * P[i][0] + n[i][1] * P[i][1]) for i in range(3))
    B = -sum(w[i] * cr(n[i], P[i]) for i in range(3))
    done = 0
    for s in [(1, 1, 1), (1, -1, 1), (-1, 1, -1), (1, 1, -1), (-1, -1, 1)]:
        for root in (math.hypot(A, B), -math.hypot(A, B)):
            # C = −Σ w_i (h0_i + s_i l_i) = root, solved for l3
            rest = sum(w[i] * (h0[i] + s[i] * d[f"l{i + 1}"]) for i in range(2))
            l3 = (-root - rest - w[2] * h0[2]) / (w[2] * s[2])
            if not 0.5 * d["l3"] < l3 < 2 * d["l3"]:
                continue
            on = dict(d, l3=l3)
            assert facts.prr_all_legs_closed_form(on) < 1e-12
            if done >= 2:
                break
            sing, ev = O.is_singular(m, on)
            if ev.search.assembles:
                assert sing, (s, root, ev.reason)
                done += 1
    assert done >= 1


def test_prp_has_no_codimension1_component():
    assert all(c.codim == 3 for c in facts.COMPONENTS["3prp.yaml"])


# -------------------------------------------------------------------- Barker


def _check_barker(signs, rng):
    name, turning, ncomp, rocking = facts.BARKER[signs]
    a, b, c, d = facts.barker_sample(signs, rng)
    assert facts.barker_class(a, b, c, d) == name
    curves = O.trace_cspace(cases.model("gen:fourbar"), dict(a=a, b=b, c=c, d=d), samples=40)
    assert len(curves) == ncomp and all(cv.closed for cv in curves), (name, a, b, c, d)
    for cv in curves:
        assert {j for j, v in cv.joints.items() if v["turns"]} == turning, (name, cv.joints)
        if rocking:
            for jn, want in zip(("J0", "J3"), rocking):
                lo, hi = cv.joints[jn]["range"]
                has0 = facts.range_contains(lo, hi, 0.0)
                haspi = facts.range_contains(lo, hi, math.pi)
                assert (has0, haspi) == ((True, False) if want == "0" else (False, True)), \
                    (name, jn, lo, hi)


@pytest.mark.parametrize("signs", list(facts.BARKER), ids=[v[0] for v in facts.BARKER.values()])
def test_barker_class_by_tracing(signs):
    _check_barker(signs, np.random.default_rng(sum((s + 2) * 3 ** k for k, s in enumerate(signs))))


def test_barker_walls_are_singular():
    m = cases.model("gen:fourbar")
    for a, b, c, d in [(1.0, 2.5, 3.0, 1.5), (1.0, 3.0, 2.0, 2.0), (1.0, 2.0, 3.0, 4.0)]:
        T = (b + d - a - c, c + d - a - b, b + c - a - d)
        assert 0 in [round(t, 12) for t in T]
        assert O.is_singular(m, dict(a=a, b=b, c=c, d=d))[0], (a, b, c, d)


# ---------------------------------------------------- chains of four-bar loops


@pytest.mark.parametrize("mm", [1, 2])
def test_fourbar_chain_components(mm):
    name = f"gen:chain:{mm}"
    m = cases.model(name)
    expected = generate.fourbar_chain_components(mm)
    for s in expected:
        c = cases.construction_support(name, tuple(s))
        assert c is not None and c.max_off_load() < 1e-10, s
        assert O.component_codimension(m, c) == 1, s
    codim1 = [s for s in O.candidate_supports(m) if tuple(sorted(s)) in
              {tuple(sorted(e)) for e in expected}]
    assert len(codim1) == mm + mm * (mm - 1) // 2


@pytest.mark.parametrize("r", [0, 4, 6])
def test_bent_6r(r):
    name = f"gen:bent:{r}"
    m = cases.model(name)
    c = cases.construction_support(name, tuple(f"J{k}" for k in range(6)))
    assert c is not None and facts.bent_6r_condition(c.design) < 1e-10
    assert facts.bent_6r_condition(cases.file_design(name)) > 0.02
    assert not O.is_singular(m)[0]


# ----------------------------------------------------------------- slow ones


def _line_hits(name, lines, seed):
    m = cases.model(name)
    rng = np.random.default_rng(seed)
    hits = []
    for k in range(lines):
        v = O.random_direction(m, rng)
        hits += O.singular_designs_on_line(m, v, span=0.6, grid=6, starts=4, seed=seed + k)
    return hits


@pytest.mark.slow
@pytest.mark.parametrize("name", STATIC)
def test_line_search_hits_lie_on_listed_components(name):
    sup1 = {tuple(sorted(c.support)): c for c in facts.codim1(name)}
    hits = _line_hits(name, 3, 11)
    if name == "3prp.yaml":
        assert hits == []
        return
    assert hits, name
    for h in hits:
        comp = sup1.get(tuple(sorted(h.support())))
        assert comp is not None, (name, h.support(), h.design)
        v = facts.closed_form_value(name, comp, h.design)
        if v is not None:
            assert v < 1e-8, (name, comp.id, v)


@pytest.mark.slow
@pytest.mark.parametrize("signs", list(facts.BARKER), ids=[v[0] for v in facts.BARKER.values()])
def test_barker_more_samples(signs):
    rng = np.random.default_rng(99)
    for _ in range(3):
        _check_barker(signs, rng)


@pytest.mark.slow
def test_fourbar_chain_3_codimensions():
    """Every graph candidate of the 3-loop chain: the 6 unions of consecutive loops are
    codimension 1, every other candidate support codimension ≥ 2."""
    name = "gen:chain:3"
    m = cases.model(name)
    expected = {tuple(sorted(e)) for e in generate.fourbar_chain_components(3)}
    for s in O.candidate_supports(m):
        c = cases.construction_support(name, tuple(s))
        if tuple(sorted(s)) in expected:
            assert c is not None and O.component_codimension(m, c) == 1, s
        elif c is not None:
            assert O.component_codimension(m, c) >= 2, s


@pytest.mark.slow
@pytest.mark.parametrize("r", [1, 2, 3, 5])
def test_bent_6r_more(r):
    test_bent_6r(r)


@pytest.mark.slow
def test_kcm_cspace_components_crosscheck(tmp_path):
    """Cross-check only: `kcm cspace --format json` counts the same components as the
    oracle's tracing for a design of each Barker class."""
    path = tmp_path / "fourbar.yaml"
    path.write_text(generate.fourbar())
    rng = np.random.default_rng(5)
    for signs, (name, _, ncomp, _) in facts.BARKER.items():
        a, b, c, d = facts.barker_sample(signs, rng)
        run = subprocess.run(_kcm() + ["cspace", str(path), "-o", str(tmp_path / "c.png"),
                                       "--set", f"a={a}", "--set", f"b={b}", "--set", f"c={c}",
                                       "--set", f"d={d}", "--format", "json"],
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stderr
        assert json.loads(run.stdout)["components"] == ncomp, name
