"""The mechanism graph: links as nodes, joints as edges, a basis of independent loops.

`Mechanism` → `MechanismGraph`, with the counts k, t, p, c, d, μ of Sec. 3.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Dict, List, Tuple

from kcm_cli.io.model import Mechanism


@dataclass(frozen=True)
class Loop:
    """An independent loop: its joints in walking order and the links between them.

    `links[i]` is the link between `joints[i-1]` and `joints[i]`; `links[0]` is where the walk
    starts and ends (the base when the loop passes through it).
    """

    joints: Tuple[str, ...]
    links: Tuple[str, ...]


@dataclass(frozen=True)
class MechanismGraph:
    """Links, joints (name, plus, minus), the base, a loop basis and the counts of Sec. 3:
    k mobile links, t joints, d design parameters, p = 3k, c = 2t, μ = p − c."""

    links: Tuple[str, ...]
    joints: Tuple[Tuple[str, str, str], ...]  # (name, plus, minus)
    base: str
    loops: Tuple[Loop, ...]
    k: int  # mobile links
    t: int  # joints
    d: int  # design parameters

    @property
    def p(self) -> int:
        return 3 * self.k

    @property
    def c(self) -> int:
        return 2 * self.t

    @property
    def mobility(self) -> int:
        """μ = p − c, the theoretical global mobility (Sec. 3)."""
        return self.p - self.c

    @property
    def gruebler(self) -> int:
        """Grübler–Kutzbach: 3(n − 1) − Σ(3 − f_i) over 1-dof joints, n links with the base."""
        return 3 * (len(self.links) - 1) - 2 * self.t


def neighbours(mech: Mechanism) -> Dict[str, List[Tuple[str, str]]]:
    """link → [(joint name, other link)] in file order."""
    adj: Dict[str, List[Tuple[str, str]]] = {l.name: [] for l in mech.links}
    for j in mech.joints:
        adj[j.plus].append((j.name, j.minus))
        adj[j.minus].append((j.name, j.plus))
    return adj


def spanning_tree(mech: Mechanism):
    """Breadth-first tree from the base: parent link and parent joint of every reached link."""
    adj = neighbours(mech)
    parent: Dict[str, Tuple[str, str]] = {mech.base: (None, None)}
    queue = deque([mech.base])
    tree = set()
    while queue:
        u = queue.popleft()
        for jn, v in adj[u]:
            if v not in parent:
                parent[v] = (u, jn)
                tree.add(jn)
                queue.append(v)
    return parent, tree


def _path_to_root(parent, link):
    path = [link]
    while parent[path[-1]][0] is not None:
        path.append(parent[path[-1]][0])
    return path


def build_graph(mech: Mechanism) -> MechanismGraph:
    r"""The graph of a mechanism and its loop basis: the fundamental loops of a
    breadth-first spanning tree from the base, each started at the base when it passes
    through it.

    Parameters
    ----------
    mech : Mechanism
        A loaded mechanism.

    Returns
    -------
    MechanismGraph

    Examples
    --------
    >>> from kcm_cli.io.loader import load_mechanism_text
    >>> fourbar = load_mechanism_text(
    ...     "name: 4R\nparameters: {a: 1, b: 2, c: 2, g: 2}\n"
    ...     "links: [ground, crank, coupler, rocker]\nbase: ground\njoints:\n"
    ...     "  - {type: R, links: [ground, crank], points: [[0, 0], [0, 0]]}\n"
    ...     "  - {type: R, links: [crank, coupler], points: [[a, 0], [0, 0]]}\n"
    ...     "  - {type: R, links: [coupler, rocker], points: [[b, 0], [c, 0]]}\n"
    ...     "  - {type: R, links: [rocker, ground], points: [[0, 0], [g, 0]]}\n")
    >>> g = build_graph(fourbar)
    >>> g.k, g.t, g.mobility, [loop.joints for loop in g.loops]
    (3, 4, 1, [('J0', 'J1', 'J2', 'J3')])
    """
    parent, tree = spanning_tree(mech)
    loops = []
    for j in mech.joints:
        if j.name in tree or j.plus not in parent or j.minus not in parent:
            continue
        # The fundamental loop of a chord: from the links' meeting point in the tree down to
        # plus, across the chord to minus, and back up the tree.
        a, b = _path_to_root(parent, j.minus), _path_to_root(parent, j.plus)
        common = next(x for x in a if x in b)
        down = b[: b.index(common)][::-1]  # child of common … plus
        up = a[: a.index(common)]  # minus … child of common
        seq = [common] + down + up
        joints = []
        for x, y in zip(seq, seq[1:] + [common]):
            if {x, y} == {j.plus, j.minus} and j.name not in joints:
                joints.append(j.name)
            else:
                joints.append(parent[y][1] if parent[y][0] == x else parent[x][1])
        loops.append(_canonical(Loop(tuple(joints), tuple(seq)), mech.base))
    return MechanismGraph(tuple(l.name for l in mech.links),
                          tuple((j.name, j.plus, j.minus) for j in mech.joints),
                          mech.base, tuple(loops), len(mech.links) - 1, len(mech.joints),
                          len(mech.parameters))


def _canonical(loop: Loop, base: str) -> Loop:
    """Start a loop at the base if it passes through it (so reports read like the paper)."""
    if base in loop.links:
        i = loop.links.index(base)
        return Loop(loop.joints[i:] + loop.joints[:i], loop.links[i:] + loop.links[:i])
    return loop
