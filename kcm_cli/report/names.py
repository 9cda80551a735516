"""Names shared by the reporters: natural ordering, LaTeX names of symbols.

Pure functions of names (strings and sympy symbols); no rich, no click.
"""
from __future__ import annotations

import functools
import re
from typing import Dict, Iterable, Sequence

import sympy

from kcm_cli.io.model import pose_names
from kcm_cli.io.printing import ordered_sstr  # noqa: F401  (re-exported for the reporters)


def natural_key(name: str):
    """link2 < link10; pose names of one link together, in θ, x, y order."""
    m = re.fullmatch(r"(theta|x|y)_(.+)", name)
    if m:
        return (0, _natural(m.group(2)), ("theta", "x", "y").index(m.group(1)))
    return (1, _natural(name), 0)


def _natural(s: str):
    return tuple((0, int(t), "") if t.isdigit() else (1, 0, t) for t in re.findall(r"\d+|\D+", s))


# ------------------------------------------------------------------------------ LaTeX


def latex_escape(s: str) -> str:
    out = []
    for ch in s:
        if ch in "\\":
            out.append(r"\textbackslash{}")
        elif ch in "&%$#_{}":
            out.append("\\" + ch)
        elif ch == "~":
            out.append(r"\textasciitilde{}")
        elif ch == "^":
            out.append(r"\textasciicircum{}")
        else:
            out.append(ch)
    return "".join(out)


def link_subscripts(links: Sequence[str]) -> Dict[str, str]:
    """link1..link7 → 1..7 (as in the paper), when every name ends in a distinct number
    after a common prefix; otherwise \\mathrm{name}."""
    parts = [re.fullmatch(r"([A-Za-z_]*?)(\d+)", l) for l in links]
    if links and all(parts):
        prefixes = {m.group(1) for m in parts}
        numbers = [m.group(2) for m in parts]
        if len(prefixes) == 1 and len(set(numbers)) == len(numbers):
            return {l: n for l, n in zip(links, numbers)}
    return {l: r"\mathrm{" + latex_escape(l) + "}" for l in links}


def pose_latex(links: Sequence[str]) -> Dict[sympy.Symbol, str]:
    """LaTeX names of θ, x, y of each mobile link (in file order), with the link's
    subscript: theta_link1 → \\theta_{1}."""
    sub = link_subscripts(list(links))
    out: Dict[sympy.Symbol, str] = {}
    for link in links:
        for name, tex in zip(pose_names(link), (r"\theta_{%s}", "x_{%s}", "y_{%s}")):
            out[sympy.Symbol(name, real=True)] = tex % sub[link]
    return out


def symbol_latex(kcm, branches: Iterable = ()) -> Dict[sympy.Symbol, str]:
    """LaTeX names: θ, x, y of each mobile link with the link's subscript, parameters as
    sympy prints them (d0 → d_{0}, beta → \\beta), the sign of each reduction branch
    ε_{J4}."""
    out = pose_latex(kcm.pose.links)
    for b in branches:
        out[b.sign] = r"\varepsilon_{\mathrm{%s}}" % latex_escape(b.joint)
    return out


_TRIG = {sympy.sin: r"\sin", sympy.cos: r"\cos", sympy.tan: r"\tan"}


def latex(e, names: Dict[sympy.Symbol, str]) -> str:
    """`e` in LaTeX with `\\cos\\theta_{1}`-style trigonometric terms (as in Eq. 11)."""
    e = sympy.sympify(e)
    names = dict(names)
    placeholders: Dict[sympy.Basic, sympy.Symbol] = {}

    def arg_latex(a):
        return names.get(a) or sympy.latex(a)

    def holder(key, text):
        if key not in placeholders:
            # '~' sorts after every letter: coefficients print first (l_{1} \cos\theta_{1}).
            s = sympy.Symbol("~%s" % sympy.sstr(key))
            placeholders[key] = s
            names[s] = text
        return placeholders[key]

    def is_simple_trig(t):
        return t.func in _TRIG and t.args[0].is_Symbol

    pows = [t for t in e.atoms(sympy.Pow)
            if is_simple_trig(t.base) and t.exp.is_Integer and t.exp > 1]
    sub = {}
    for t in sorted(pows, key=sympy.default_sort_key):
        sub[t] = holder(t, r"%s^{%s}%s" % (_TRIG[t.base.func], t.exp, arg_latex(t.base.args[0])))
    e = e.xreplace(sub)
    trig = [t for t in e.atoms(sympy.sin, sympy.cos, sympy.tan) if is_simple_trig(t)]
    sub = {}
    for t in sorted(trig, key=sympy.default_sort_key):
        sub[t] = holder(t, r"%s%s" % (_TRIG[t.func], arg_latex(t.args[0])))
    e = e.xreplace(sub)
    return sympy.latex(e, symbol_names=names)


@functools.lru_cache(maxsize=4096)
def _trigsimp(e):
    return sympy.trigsimp(e)


def shown(e, simplify: bool = False):
    """`e` as displayed: with `simplify`, trigonometric sums folded (sympy.trigsimp), so
    s1*c4 - c1*s4 prints as sin(theta_link1 - theta_link4) as in Eq. 16. Equal to `e`."""
    if not simplify or not isinstance(e, sympy.Basic) or not e.has(sympy.sin, sympy.cos):
        return e
    return _trigsimp(e)


def shorten(text: str, limit: int = 400) -> str:
    """Very long expressions cut for reading on a terminal (JSON keeps them whole)."""
    if len(text) <= limit:
        return text
    return text[: limit // 2] + f" … [{len(text)} characters; whole in --format json]"
