"""The package's folders are the pipeline's stages, and imports run one way only.

io → kinematics → singular → numeric → report → cli (docs/architecture.md). A module may
import from its own stage, from earlier stages and from `kcm_cli.deadline` (shared by
all); the heavy or user-facing libraries each have one home. Imports inside functions
count too; imports under `if TYPE_CHECKING:` (annotations only) do not.
"""
import ast
import subprocess
import sys

import pytest

from paths import ROOT

PACKAGE = ROOT / "kcm_cli"
STAGES = ("io", "kinematics", "singular", "numeric", "report", "cli")
SHARED = {"deadline"}
# Which stages may import a library (the library's one home).
HOMES = {
    "click": {"cli"},
    "yaml": {"io"},
    "rich": {"report", "cli"},
    "matplotlib": {"report"},
    "jinja2": {"report"},
}
# What report may take from numeric at run time: plain geometry of a computed scene.
REPORT_FROM_NUMERIC = {"kcm_cli.numeric.geometry"}
# What singular may never import: it is purely symbolic.
NOT_IN_SINGULAR = {"numpy", "scipy"}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts.pop()
        yield ".".join(parts), path


# The one exception to "earlier stages never import report": a result class's notebook
# repr (`_repr_html_`, `_repr_latex_`, …) may import the notebook reporters inside that
# method, at display time (docs/notebook.md). Any other import there is still checked.
NOTEBOOK_REPORTERS = "kcm_cli.report.notebook"


def _is_repr(node) -> bool:
    return isinstance(node, ast.FunctionDef) and node.name.startswith("_repr_") \
        and node.name.endswith("_")


def _is_type_checking(node) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports_of(module: str, path) -> list:
    """(imported module, line) for every run-time import of one module."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []

    def visit(node, in_repr=False):
        for child in ast.iter_child_nodes(node):
            if _is_repr(child):
                visit(child, True)
                continue
            if isinstance(child, ast.If) and _is_type_checking(child):
                for sub in child.orelse:
                    visit(sub)
                continue
            if isinstance(child, ast.Import):
                out.extend((a.name, child.lineno) for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[:len(base) - child.level + 1]
                    name = ".".join(base + ([child.module] if child.module else []))
                else:
                    name = child.module
                if not (in_repr and name == NOTEBOOK_REPORTERS):
                    out.append((name, child.lineno))
            visit(child, in_repr)

    visit(tree)
    return out


def stage_of(module: str):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "kcm_cli" else None


MODULES = list(_modules())


def test_every_module_belongs_to_a_stage():
    """Nothing lives beside the stages but the API, the entry point and the deadline."""
    loose = [m for m, _ in MODULES
             if stage_of(m) not in STAGES + tuple(SHARED) + ("__main__", None)]
    assert loose == []


@pytest.mark.parametrize("module,path", MODULES, ids=[m for m, _ in MODULES])
def test_imports_run_one_way(module, path):
    """No module imports from a later stage; libraries are imported only in their home."""
    here = stage_of(module)
    if here not in STAGES:
        return  # the public API and `python -m kcm_cli` sit above all stages
    wrong = []
    for name, line in imports_of(module, path):
        target = stage_of(name)
        top = name.split(".")[0]
        if target in STAGES and STAGES.index(target) > STAGES.index(here):
            if not (here == "report" and target == "numeric"):
                wrong.append(f"{path.name}:{line}: {here} imports later stage {name}")
        if here == "report" and target == "numeric" and name not in REPORT_FROM_NUMERIC:
            wrong.append(f"{path.name}:{line}: report imports {name} (reporters never "
                         "compute)")
        if name == "kcm_cli" and here != "cli":
            wrong.append(f"{path.name}:{line}: {here} imports the public API")
        if top in HOMES and here not in HOMES[top]:
            wrong.append(f"{path.name}:{line}: {top} belongs in {sorted(HOMES[top])}")
        if top == "matplotlib" and not module.startswith("kcm_cli.report.figures"):
            wrong.append(f"{path.name}:{line}: matplotlib outside report/figures")
        if here == "singular" and top in NOT_IN_SINGULAR:
            wrong.append(f"{path.name}:{line}: singular imports {top} (purely symbolic)")
    assert wrong == []


def test_the_rules_catch_a_wrong_import(tmp_path):
    """The checker itself: a singular module importing numeric and click is flagged."""
    bad = tmp_path / "bad.py"
    bad.write_text("import click\nfrom kcm_cli.numeric.solve import solve_pose\n"
                   "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                   "    from kcm_cli.report import names\n")
    found = [n for n, _ in imports_of("kcm_cli.singular.bad", bad)]
    assert found == ["click", "kcm_cli.numeric.solve", "typing"]


def test_the_notebook_exception_is_narrow(tmp_path):
    """Only `_repr_*_` methods, and only the notebook reporters: anything else is flagged."""
    bad = tmp_path / "bad.py"
    bad.write_text("class A:\n"
                   "    def _repr_html_(self):\n"
                   "        from kcm_cli.report.notebook import x\n"
                   "        from kcm_cli.report.text import y\n"
                   "    def show(self):\n"
                   "        from kcm_cli.report.notebook import z\n")
    found = [n for n, _ in imports_of("kcm_cli.io.bad", bad)]
    assert found == ["kcm_cli.report.text", "kcm_cli.report.notebook"]


def test_reporting_loads_no_solver():
    """Importing every reporter (figures included) loads none of numeric's solvers."""
    code = ("import sys, pkgutil, importlib, kcm_cli.report as r\n"
            "for m in pkgutil.walk_packages(r.__path__, 'kcm_cli.report.'):\n"
            "    importlib.import_module(m.name)\n"
            "print(' '.join(sorted(m for m in sys.modules if m.startswith('kcm_cli.numeric'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.split()
    assert set(out) <= {"kcm_cli.numeric"} | REPORT_FROM_NUMERIC
