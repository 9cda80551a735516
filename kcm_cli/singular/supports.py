"""Where a self-stress can live: chains of binary links and the supports they form.

A cokernel vector λ of JF (λᵀ JF = 0) is a system of joint reactions in equilibrium on every
mobile link (a self-stress). A mobile link that carries exactly one loaded joint cannot be in
equilibrium, nor can the base (the reactions on all links sum to zero, so those on the base
do too), so the loaded joints (the *support*) form a sub-mechanism in which every link,
the base included, has no loaded joint or two or more. Links with exactly two joints pass one wrench on
unchanged, so maximal chains of them are loaded all or nothing. This module enumerates the
candidate supports as sets of such chains; it knows graphs, not geometry.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from typing import Dict, List, Optional, Tuple

from kcm_cli.io.model import Mechanism

MAX_CHAINS = 16  # 2^16 subsets at most; beyond that the enumeration is reported incomplete


@dataclass(frozen=True)
class Chain:
    """A maximal path of joints whose interior links each have exactly two joints.

    `links[0]` and `links[-1]` are its ends (the base or links with ≠ 2 joints); `joints[i]`
    joins `links[i]` and `links[i+1]`.
    """

    links: Tuple[str, ...]
    joints: Tuple[str, ...]

    @property
    def ends(self) -> Tuple[str, str]:
        return self.links[0], self.links[-1]

    def reversed(self) -> "Chain":
        return Chain(self.links[::-1], self.joints[::-1])


@dataclass(frozen=True)
class Support:
    """A candidate support: chains that can carry a self-stress together."""

    chains: Tuple[Chain, ...]

    @property
    def joints(self) -> Tuple[str, ...]:
        return tuple(j for c in self.chains for j in c.joints)

    @property
    def links(self) -> Tuple[str, ...]:
        seen: List[str] = []
        for c in self.chains:
            for l in c.links:
                if l not in seen:
                    seen.append(l)
        return tuple(seen)

    def ends_at(self, link: str) -> int:
        return sum((c.ends[0] == link) + (c.ends[1] == link) for c in self.chains)

    def branch_links(self, base: str) -> Tuple[str, ...]:
        """Mobile links where three or more loaded chains meet."""
        out = []
        for c in self.chains:
            for l in c.ends:
                if l != base and l not in out and self.ends_at(l) >= 3:
                    out.append(l)
        return tuple(out)

    def is_loop(self, base: str) -> bool:
        return not self.branch_links(base)


def _degrees(mech: Mechanism) -> Dict[str, int]:
    deg = {l.name: 0 for l in mech.links}
    for j in mech.joints:
        deg[j.plus] += 1
        deg[j.minus] += 1
    return deg


def chains(mech: Mechanism) -> Tuple[Chain, ...]:
    """Every maximal chain, each once, in file order of its first joint."""
    deg = _degrees(mech)
    by_link: Dict[str, List] = {l.name: [] for l in mech.links}
    for j in mech.joints:
        by_link[j.plus].append(j)
        by_link[j.minus].append(j)

    def is_node(link: str) -> bool:
        return link == mech.base or deg[link] != 2

    used = set()
    out: List[Chain] = []
    starts = [l.name for l in mech.links if is_node(l.name)]
    for start in starts:
        for j in by_link[start]:
            if j.name in used:
                continue
            links, joints = [start], []
            cur, via = start, j
            while True:
                used.add(via.name)
                joints.append(via.name)
                cur = via.other(cur)
                links.append(cur)
                if is_node(cur):
                    break
                via = next(k for k in by_link[cur] if k.name != via.name)
                if via.name in used:  # a cycle of two-joint links closed on itself
                    break
            out.append(Chain(tuple(links), tuple(joints)))
    order = {j.name: i for i, j in enumerate(mech.joints)}
    return tuple(sorted(out, key=lambda c: min(order[x] for x in c.joints)))


def _connected_without_base(group: Tuple[Chain, ...], base: str) -> bool:
    """Connected once the base is cut into one node per chain end (the base needs no
    equilibrium, so stresses meeting only there are independent)."""
    if len(group) == 1:
        return True
    mobile = {}
    for i, c in enumerate(group):
        for l in c.ends + tuple(c.links[1:-1]):
            if l != base:
                mobile.setdefault(l, set()).add(i)
    seen, todo = {0}, [0]
    while todo:
        i = todo.pop()
        for l in group[i].links:
            for k in mobile.get(l, ()):
                if k not in seen:
                    seen.add(k)
                    todo.append(k)
    return len(seen) == len(group)


def supports(mech: Mechanism, max_chains: int = MAX_CHAINS) -> Tuple[Tuple[Support, ...], bool]:
    """All candidate supports, smallest first; and whether the enumeration was complete."""
    deg = _degrees(mech)
    usable = [c for c in chains(mech)
              if all(l == mech.base or deg[l] >= 2 for l in c.ends)]
    complete = len(usable) <= max_chains
    pool = usable[:max_chains]
    out: List[Support] = []
    for size in range(1, len(pool) + 1):
        for group in combinations(pool, size):
            s = Support(group)
            if any(l != mech.base and s.ends_at(l) == 1 for c in group for l in c.ends):
                continue
            if s.ends_at(mech.base) == 1:
                # The whole support is in equilibrium, so the reactions on the base balance
                # too: a single loaded joint there carries nothing (a duplicate of the
                # smaller support without that chain).
                continue
            if _connected_without_base(group, mech.base):
                out.append(s)
    return tuple(out), complete


def walk_loop(support: Support, base: str) -> Optional[Chain]:
    """A single-loop support as one closed walk (a Chain whose ends coincide), starting
    at the base when the loop passes through it."""
    if not support.is_loop(base):
        return None
    pending = list(support.chains)
    nodes = [l for c in pending for l in c.ends]
    start = base if base in nodes else nodes[0]
    first = next(c for c in pending if start in c.ends)
    pending.remove(first)
    walk = first if first.ends[0] == start else first.reversed()
    links, joints = list(walk.links), list(walk.joints)
    while pending:
        here = links[-1]
        nxt = next((c for c in pending if here in c.ends), None)
        if nxt is None:
            return None
        pending.remove(nxt)
        nxt = nxt if nxt.ends[0] == here else nxt.reversed()
        links += list(nxt.links[1:])
        joints += list(nxt.joints)
    if links[-1] != links[0]:
        return None
    return Chain(tuple(links), tuple(joints))
