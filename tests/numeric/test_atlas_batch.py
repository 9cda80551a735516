"""`numeric.batch` (kcm check --designs) and `numeric.parallel`: the batch agrees with the
one-design check, reads its CSV strictly, and gives the same output for 1 and 2 workers
and on a Dask cluster (a `distributed.LocalCluster`)."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
import sympy

from kcm_cli.numeric.batch import DesignsError, check_designs, read_designs
from kcm_cli.numeric.check import check_design
from kcm_cli.report import dumps, render
from kcm_cli.singular.analyse import analyse


@pytest.fixture(scope="module")
def fourbar_analysis(fourbar):
    return analyse(fourbar)


def _designs(n, seed=0):
    return np.random.default_rng(seed).uniform(0.5, 5.0, (n, 4))


def test_batch_agrees_with_check(fourbar, fourbar_analysis):
    """Margins and nearest factors of the batch equal `kcm check`'s for the four-bar
    (linear factors: the first-order distance is the exact one, when the nearest design
    keeps every length positive)."""
    X = _designs(6, seed=1)
    b = check_designs(fourbar, fourbar_analysis, X)
    for i, x in enumerate(X):
        r = check_design(fourbar, fourbar_analysis, dict(zip(b.parameters, x)))
        assert b.verdicts[i] == ("regular" if r.regular else "singular")
        assert b.margins[i] == pytest.approx(r.margin, rel=1e-6)
        assert b.walls[b.nearest[i]].text == r.nearest.factor


def test_batch_on_a_wall_and_refused(fourbar, fourbar_analysis):
    X = np.array([[1.0, 3.5, 2.5, 3.0], [1.0, 3.5, 1.5, 3.0], [-1.0, 3.5, 2.5, 3.0]])
    b = check_designs(fourbar, fourbar_analysis, X)
    # 1 + 3.5 − 1.5 − 3 = 0: on the condition.
    assert b.verdicts == ("regular", "singular", "refused")
    assert b.margins[1] == 0.0 and np.isnan(b.margins[2])
    assert not b.passes()


def test_batch_cells(fourbar, fourbar_analysis):
    """Rows of one sign vector share one traced cell."""
    X = np.array([[1.0, 3.5, 2.5, 3.0], [1.1, 3.4, 2.6, 3.0], [3.0, 3.5, 2.5, 1.0]])
    b = check_designs(fourbar, fourbar_analysis, X, cells=True)
    assert b.cell_index.tolist() == [0, 0, 1]
    assert [c.label for c in b.cells] == ["crank-rocker", "crank-crank"]


def test_read_designs(tmp_path, fourbar):
    base = {"l1": 1.0, "l2": 3.5, "l3": 2.5, "l4": 3.0}
    p = tmp_path / "d.csv"
    p.write_text("l3, l1\n2.0,1.5\n2.2,1.0\n")
    X = read_designs(str(p), fourbar, base)
    assert X.tolist() == [[1.5, 3.5, 2.0, 3.0], [1.0, 3.5, 2.2, 3.0]]
    for text, where in [("l1,nope\n1,2\n", ":1: unknown parameter"),
                        ("l1,l2\n1,2\n3,x\n", ":3: l2: 'x' is not a number"),
                        ("l1,l2\n1,2\n3\n", ":3: 1 value(s)"),
                        ("l1\ninf\n", ":2: l1: not a finite number"),
                        ("", ":1: expected a header")]:
        p.write_text(text)
        with pytest.raises(DesignsError, match=re.escape(where)):
            read_designs(str(p), fourbar, base)


def _json(b):
    return dumps(render("designs", "json", b))


def test_workers_identical(fourbar, fourbar_analysis, monkeypatch):
    """Two worker processes give byte-identical JSON to one (blocks of 500 designs)."""
    import kcm_cli.numeric.batch as batch

    monkeypatch.setattr(batch, "BLOCK", 500)
    X = _designs(1500, seed=2)
    one = check_designs(fourbar, fourbar_analysis, X, workers=1)
    two = check_designs(fourbar, fourbar_analysis, X, workers=2)
    assert _json(one) == _json(two)


def test_dask_local_cluster_identical(fourbar, fourbar_analysis, monkeypatch):
    """The Dask path: a LocalCluster of 2 workers gives byte-identical JSON to
    --workers 1, cells included."""
    distributed = pytest.importorskip("distributed")
    import kcm_cli.numeric.batch as batch

    monkeypatch.setattr(batch, "BLOCK", 400)
    X = np.vstack([_designs(1200, seed=3), [[1.0, 3.5, 2.5, 3.0], [3.0, 3.5, 2.5, 1.0]]])
    one = check_designs(fourbar, fourbar_analysis, X, workers=1)
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        dask = check_designs(fourbar, fourbar_analysis, X, scheduler=cluster.scheduler_address)
        few = X[-2:]
        cells_dask = check_designs(fourbar, fourbar_analysis, few, cells=True,
                                   scheduler=cluster.scheduler_address)
    assert _json(one) == _json(dask)
    cells_one = check_designs(fourbar, fourbar_analysis, few, cells=True, workers=1)
    assert _json(cells_one) == _json(cells_dask)


def test_run_tasks_order_progress_and_deadline():
    """Results in task order, progress (done, total) after each, nothing after the
    deadline (slots None)."""
    from kcm_cli.deadline import Deadline
    from kcm_cli.numeric.parallel import run_tasks

    ticks = []
    assert run_tasks(abs, [-3, 1, -2], progress=lambda d, n: ticks.append((d, n))) == [3, 1, 2]
    assert ticks == [(1, 3), (2, 3), (3, 3)]
    assert run_tasks(abs, [-1, -2], workers=2) == [1, 2]
    gone = Deadline(0.0)
    assert run_tasks(abs, [-1, -2], deadline=gone) == [None, None]


def test_identically_zero_factor_makes_every_design_singular():
    """A condition whose factor is identically 0 (the symbolic parallelogram family) is
    not a wall, and every design of a batch is singular, as `kcm check` says."""
    from kcm_cli.io.loader import load_mechanism
    from paths import CORPUS

    mech = load_mechanism(CORPUS / "degenerate_parallelogram_symbolic.yaml")
    an = analyse(mech)
    b = check_designs(mech, an, np.array([[1.0, 2.0], [2.0, 2.0]]))
    assert b.verdicts == ("singular", "singular") and b.margins.tolist() == [0.0, 0.0]
    assert not check_design(mech, an, {"a": 1.0, "b": 2.0}).regular


def test_projection_keeps_positive_parameters(fourbar, fourbar_analysis):
    """Onto l1 + l2 − l3 − l4 = 0 from (0.1, 0.1, 3, 0.2): the unbounded closest point has
    l4 = 0.2 − 0.75 < 0; with l4 ≥ 0 the nearest point holds l4 = 0 and moves l1, l2, l3
    by 2.8/3 each (by hand): distance √(3·(2.8/3)² + 0.2²)."""
    from kcm_cli.numeric.walls import Walls

    w = Walls(fourbar, fourbar_analysis)
    l1, l2, l3, l4 = fourbar.design_symbols
    k = next(i for i, wall in enumerate(w.walls)
             if sympy.expand(wall.expr - (l1 + l2 - l3 - l4)) == 0
             or sympy.expand(wall.expr + (l1 + l2 - l3 - l4)) == 0)
    x = np.array([[0.1, 0.1, 3.0, 0.2]])
    dist, ok = w._project(k, x, np.ones((1, 4)), np.zeros(4, bool), np.ones(4, bool), 40,
                          np.array([1e-12]))
    assert ok[0]
    assert dist[0] == pytest.approx(math.sqrt(3 * (2.8 / 3) ** 2 + 0.2 ** 2), rel=1e-9)
    # Without the bound it would be the plain first-order distance 3/2.
    dist, ok = w._project(k, x, np.ones((1, 4)), np.zeros(4, bool), np.zeros(4, bool), 40,
                          np.array([1e-12]))
    assert dist[0] == pytest.approx(1.5, rel=1e-9)


@pytest.mark.slow
def test_batch_margin_is_the_projected_distance_with_angles(load_catalogue):
    """The 3-RPR's factors are quartic in lengths and trigonometric in its two angle
    parameters: the batch's margin (projected Newton, angles weighted by L) equals the
    one-design check's exact distance on every row whose projection settled, and a row
    that did not settle is counted in a note."""
    from kcm_cli.io.design import resolve_design

    mech = load_catalogue("3rpr")
    an = analyse(mech)
    names = [p.name for p in mech.parameters]
    x0 = resolve_design(mech, None).vector
    rng = np.random.default_rng(3)
    X = np.array([x0 * rng.uniform(0.3, 1.7, len(x0)) for _ in range(8)])
    b = check_designs(mech, an, X)
    from kcm_cli.numeric.walls import Walls

    angle = np.array([p.angle for p in mech.parameters])
    positive = np.array([p.positive for p in mech.parameters])
    _, _, settled = Walls(mech, an).nearest(X, angle, positive)
    assert settled.sum() >= 6
    for i, x in enumerate(X):
        if not settled[i]:
            continue
        r = check_design(mech, an, dict(zip(names, x)))
        assert b.margins[i] == pytest.approx(r.margin, rel=1e-6)

    # A curved wall (quartic in the lengths, trigonometric in the angles): the projection's
    # distance is the constrained minimum found independently by SLSQP (scipy).
    from scipy.optimize import minimize

    w = Walls(mech, an)
    k = next(i for i, wall in enumerate(w.walls)
             if any(sympy.degree(wall.expr, s) > 1 for s in wall.expr.free_symbols))
    f = sympy.lambdify([list(mech.design_symbols)], w.walls[k].expr, "numpy")
    x = X[3]
    L = float(np.sqrt(np.mean(x[~angle] ** 2)))
    scale = np.where(angle, L, 1.0)
    dist, ok = w._project(k, x[None, :], scale[None, :], angle, positive, 40,
                          np.array([1e-9 * L * 10]))
    assert ok[0]
    res = minimize(lambda m: float(np.sum((m - x * scale) ** 2)), x * scale,
                   constraints=[{"type": "eq", "fun": lambda m: f(m / scale)}],
                   bounds=[(0, None) if p else (None, None) for p in positive],
                   method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    assert res.success
    assert dist[0] == pytest.approx(math.sqrt(res.fun), rel=1e-5)
    unsettled = int((~settled).sum())
    assert any(f"{unsettled} design(s)" in n for n in b.notes) == bool(unsettled)
