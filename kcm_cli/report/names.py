"""Names shared by the reporters: natural ordering, LaTeX names of symbols.

Pure functions of names (strings and sympy symbols); no rich, no click.
"""
from __future__ import annotations

import functools
import re
from typing import Dict, Iterable, Optional, Sequence

import sympy

from kcm_cli.io.model import pose_names
from kcm_cli.io.printing import ordered_sstr, ordered_terms  # noqa: F401  (ordered_sstr re-exported for the reporters)


def natural_key(name: str):
    """link2 < link10; pose names of one link together, in θ, x, y order."""
    m = re.fullmatch(r"(theta|x|y)_(.+)", name)
    if m:
        return (0, _natural(m.group(2)), ("theta", "x", "y").index(m.group(1)))
    return (1, _natural(name), 0)


def _natural(s: str):
    return tuple((0, int(t), "") if t.isdigit() else (1, 0, t) for t in re.findall(r"\d+|\D+", s))


# ------------------------------------------------------------------------------ LaTeX


# Characters kcm's sentences use, written so that pdflatex (without unicode math) takes them.
_UNICODE = {"–": "--", "—": "---", "−": "\\ensuremath{-}", "±": "\\ensuremath{\\pm}",
            "×": "\\ensuremath{\\times}", "≤": "\\ensuremath{\\leq}",
            "≥": "\\ensuremath{\\geq}", "≠": "\\ensuremath{\\neq}",
            "→": "\\ensuremath{\\to}", "…": "\\dots{}", "·": "\\ensuremath{\\cdot}",
            "θ": "\\ensuremath{\\theta}", "μ": "\\ensuremath{\\mu}",
            "λ": "\\ensuremath{\\lambda}", "σ": "\\ensuremath{\\sigma}",
            "π": "\\ensuremath{\\pi}", "Σ": "\\ensuremath{\\Sigma}",
            "κ": "\\ensuremath{\\kappa}", "δ": "\\ensuremath{\\delta}",
            "ε": "\\ensuremath{\\varepsilon}", "ρ": "\\ensuremath{\\rho}"}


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
        elif ch in _UNICODE:
            out.append(_UNICODE[ch])
        else:
            out.append(ch)
    return "".join(out)


# Greek letters a name may be spelled as (alpha → \alpha): sympy's list.
_GREEK = frozenset("alpha beta gamma delta epsilon zeta eta theta iota kappa lamda lambda mu "
                   "nu xi omicron pi rho sigma tau upsilon phi chi psi omega Gamma Delta Theta "
                   "Lambda Xi Pi Sigma Upsilon Phi Psi Omega varepsilon vartheta varphi "
                   "ell".split()) | {"eps"}
_ALIAS = {"lamda": "lambda", "eps": "varepsilon"}  # sympy's spelling; kcm's branch signs


def _base(letters: str) -> str:
    if letters in _GREEK:
        return "\\" + _ALIAS.get(letters, letters)
    if len(letters) == 1:
        return letters
    return r"\mathrm{%s}" % latex_escape(letters)


def _subscript(text: str) -> str:
    """A subscript: digits as they are, a word upright (\\mathrm), a Greek name as its letter."""
    if text.isdigit():
        return text
    if text in _GREEK:
        return _base(text)
    return r"\mathrm{%s}" % latex_escape(text)


def symbol_tex(name: str) -> str:
    """THE subscript convention of every LaTeX output, for any name kcm prints.

    A name is a base and an optional subscript: trailing digits (d0 → d_{0}, alpha1 →
    \\alpha_{1}) or what follows the first underscore (l_tern → l_{\\mathrm{tern}},
    theta_crank → \\theta_{\\mathrm{crank}}). A one-letter base is italic, a Greek name its
    letter, a longer word upright (\\mathrm). The file's `latex:` names replace this
    (`latex_names`)."""
    m = re.fullmatch(r"([A-Za-z]+?)(\d+)", name) or re.fullmatch(r"([A-Za-z]+)_(.+)", name)
    if name in _GREEK or not m:
        return _base(name) if re.fullmatch(r"[A-Za-z]+", name) else \
            r"\mathrm{%s}" % latex_escape(name)
    base, sub = m.group(1), m.group(2)
    if base in _GREEK or len(base) == 1 or sub.isdigit():
        return "%s_{%s}" % (_base(base), _subscript(sub))
    return r"\mathrm{%s}" % latex_escape(name)


def link_subscripts(links: Sequence[str], given: Optional[Dict[str, str]] = None
                    ) -> Dict[str, str]:
    """The subscript of each link's θ, x, y: the file's `latex:` name if given; else
    link1..link7 → 1..7 (the paper's θ_1, …) when every name ends in a distinct number after
    a common prefix; else the name upright (\\mathrm{crank})."""
    given = given or {}
    parts = [re.fullmatch(r"([A-Za-z_]*?)(\d+)", l) for l in links]
    out = {l: _subscript(l) for l in links}
    if links and all(parts):
        prefixes = {m.group(1) for m in parts}
        numbers = [m.group(2) for m in parts]
        if len(prefixes) == 1 and len(set(numbers)) == len(numbers):
            out = {l: n for l, n in zip(links, numbers)}
    out.update({l: t for l, t in given.items() if t and l in out})
    return out


def latex_names(links: Sequence[str], mech=None, branches: Iterable = ()) -> Dict[str, str]:
    """LaTeX names by symbol name: θ, x, y of each mobile link with its subscript
    (theta_link1 → \\theta_{1}), the parameters (the file's `latex:` names, else
    `symbol_tex`), the sign ε of each reduction branch. Any other name: `symbol_tex`."""
    given_links = {l.name: l.latex for l in getattr(mech, "links", ()) if l.latex}
    sub = link_subscripts(list(links), given_links)
    out: Dict[str, str] = {}
    for link in links:
        for name, tex in zip(pose_names(link), (r"\theta_{%s}", "x_{%s}", "y_{%s}")):
            out[name] = tex % sub[link]
    for p in getattr(mech, "parameters", ()):
        out[p.name] = p.latex or symbol_tex(p.name)
    for b in branches:
        out[b.sign.name] = r"\varepsilon_{\mathrm{%s}}" % latex_escape(b.joint)
    return out


def pose_latex(links: Sequence[str], mech=None) -> Dict[str, str]:
    """`latex_names` of the pose parameters (and the file's parameters, with `mech`)."""
    return latex_names(links, mech)


def symbol_latex(kcm, branches: Iterable = ()) -> Dict[str, str]:
    """`latex_names` of a KCM's mechanism (pose, parameters, branch signs)."""
    return latex_names(kcm.pose.links, kcm.mechanism, branches)


_TRIG = {sympy.sin: r"\sin", sympy.cos: r"\cos", sympy.tan: r"\tan"}


def latex(e, names: Dict, order: Sequence[str] = ()) -> str:
    """`e` in LaTeX with `\\cos\\theta_{1}`-style trigonometric terms (as in Eq. 11).

    `names` maps symbol names (or symbols) to LaTeX; every other symbol is written by
    `symbol_tex`, so one convention holds in every output. With `order` (parameter names),
    a sum's terms are written in that order, as the compact line reads them
    (`l_{1} + l_{2} - l_{3} - l_{4}`, never sympy's sorted order)."""
    e = sympy.sympify(e)
    if order and isinstance(e, sympy.Add):
        return _ordered_sum(e, names, order)
    by_name = {getattr(k, "name", k): v for k, v in names.items()}
    symbol_names: Dict[sympy.Basic, str] = {
        s: by_name.get(s.name) or symbol_tex(s.name) for s in e.free_symbols
        if isinstance(s, sympy.Symbol)}
    placeholders: Dict[sympy.Basic, sympy.Symbol] = {}

    def arg_latex(a):
        return symbol_names.get(a) or sympy.latex(a, symbol_names=symbol_names)

    def holder(key, text):
        if key not in placeholders:
            # '~' sorts after every letter: coefficients print first (l_{1} \cos\theta_{1}).
            s = sympy.Symbol("~%s" % sympy.sstr(key))
            placeholders[key] = s
            symbol_names[s] = text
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
    return sympy.latex(e, symbol_names=symbol_names)


def _ordered_sum(e: sympy.Add, names: Dict, order: Sequence[str]) -> str:
    """A sum's terms in the order of the parameters they hold (as `ordered_sstr`)."""
    out = ""
    for k, t in enumerate(ordered_terms(e, order)):
        neg = t.could_extract_minus_sign()
        u = -t if neg else t
        s = latex(u, names)
        if isinstance(u, sympy.Add):
            s = r"\left(%s\right)" % s
        out += ("-" if neg else "") + s if k == 0 else (" - " if neg else " + ") + s
    return out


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
