"""Mechanism files written on the fly for growth series (they are not in the catalogue).

    nr_chain(n, directory) → path of a closed chain of n R joints (ground + n − 1 links)
"""
from __future__ import annotations

from pathlib import Path


def nr_chain_yaml(n: int) -> str:
    """A single loop of n R joints along x, lengths l1 … ln > 0; its condition is
    Σ ± lᵢ = 0 (2ⁿ⁻¹ factors, the all-plus one ruled out by positivity)."""
    vals = [round(1.0 + 0.37 * i, 2) for i in range(1, n)]
    vals.append(round(0.55 * sum(vals) + 0.013, 3))  # the ground link: assembles, regular
    lines = [f"name: {n}R chain", f"description: Single loop of {n} revolute joints "
             f"(benchmark; expected condition sum of ± l_i = 0, {2 ** (n - 1)} factors).",
             "parameters:"]
    lines += [f"  l{i + 1}: {{positive: true, value: {v}}}" for i, v in enumerate(vals)]
    links = ["ground"] + [f"link{i}" for i in range(1, n)]
    lines += [f"links: [{', '.join(links)}]", "base: ground", "joints:",
              "  - {type: R, links: [ground, link1], points: [[0, 0], [0, 0]]}"]
    for i in range(1, n - 1):
        lines.append(f"  - {{type: R, links: [link{i}, link{i + 1}], "
                     f"points: [[l{i}, 0], [0, 0]]}}")
    lines.append(f"  - {{type: R, links: [link{n - 1}, ground], "
                 f"points: [[l{n - 1}, 0], [l{n}, 0]]}}")
    return "\n".join(lines) + "\n"


def nr_chain(n: int, directory) -> Path:
    """Write chain{n}.yaml into `directory`; its path."""
    path = Path(directory) / f"chain{n}.yaml"
    path.write_text(nr_chain_yaml(n))
    return path
