"""Where a self-stress can live: chains of binary links and the supports they form.

A cokernel vector λ of JF (λᵀ JF = 0) is a system of joint reactions in equilibrium on every
mobile link (a self-stress). A mobile link that carries exactly one loaded joint cannot be in
equilibrium, nor can the base (the reactions on all links sum to zero, so those on the base
do too), so the loaded joints (the *support*) form a sub-mechanism in which every link,
the base included, has no loaded joint or two or more. Links with exactly two joints pass one wrench on
unchanged, so maximal chains of them are loaded all or nothing. This module enumerates the
candidate supports as sets of such chains, grown chain by chain (so the work follows the
connected candidates, not all subsets), and counts each before any symbolic work; it
knows graphs, not geometry.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Dict, List, Optional, Sequence, Tuple

from kcm_cli.io.model import Mechanism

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
    order: Tuple[int, ...] = field(default=(), compare=False)  # the chains' indices (sorting)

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


MAX_VISITS = 200_000  # partial supports the search visits at most; beyond: incomplete


@dataclass(frozen=True)
class SupportSearch:
    """What the enumeration found: `supports` (the candidates that pass the count, smallest
    first), `overconstrained` (candidates the unloaded rest over-constrains, by counting:
    their designs have codimension ≥ 2), `visited` (partial supports the search looked at:
    the work it did) and `complete` (False when the search stopped at `MAX_VISITS`)."""

    supports: Tuple[Support, ...]
    overconstrained: Tuple[Support, ...]
    visited: int
    complete: bool
    pruned: int = 0  # partial supports not grown: every completion over-constrained

    @property
    def candidates(self) -> Tuple[Support, ...]:
        """Every structural candidate, counted or not, smallest first."""
        return _ordered(self.supports + self.overconstrained)


class _Counter:
    """The count of `components.excess` (μ + 2t − 3k + floating + free turns) for sets of
    chains, from per-chain and per-link data computed once: shared by every candidate."""

    def __init__(self, mech: Mechanism, pool: Sequence[Chain]):
        import sympy

        self.base = mech.base
        self.mu = 3 * len(mech.mobile_links) - 2 * len(mech.joints)
        joint = {j.name: j for j in mech.joints}

        def key(jn: str, link: str):
            return tuple(sympy.expand(x) for x in joint[jn].point_on(link))

        # Each chain: its joint count, its interior links that turn (both joints at one
        # point of the link), and, per end, the end joint's point on the end link.
        self.pool_ends = [c.ends for c in pool]
        self.joints = [len(c.joints) for c in pool]
        self.interior = [len(c.links) - 2 for c in pool]
        self.turns = [sum(key(c.joints[i - 1], c.links[i]) == key(c.joints[i], c.links[i])
                          for i in range(1, len(c.links) - 1)) for c in pool]
        self.end_points = [((c.links[0], key(c.joints[0], c.links[0])),
                            (c.links[-1], key(c.joints[-1], c.links[-1]))) for c in pool]
        # The count is a sum over chains (3 − n + interior turns) and links (a turn, −3 for a
        # mobile one): each chain's share goes to its ends (all of it to the mobile end
        # when the other is the base), so that a bound per link bounds every completion.
        self.share: List[List[Tuple[str, Fraction]]] = []
        for i, c in enumerate(pool):
            g = Fraction(3 - self.joints[i] + self.turns[i])
            ends = [l for l in c.ends]
            mobile = [l for l in ends if l != self.base]
            if len(mobile) == 1:
                self.share.append([(l, g if l != self.base else Fraction(0)) for l in ends])
            else:
                self.share.append([(ends[0], g / 2), (ends[1], g / 2)])
        self.at: Dict[str, List[int]] = {}
        for i, c in enumerate(pool):
            for l in dict.fromkeys(c.ends):
                self.at.setdefault(l, []).append(i)
        self.fresh = {l: self._link_bound(l, (), self.at[l]) for l in self.at if l != self.base}

    def _ends_at(self, i: int, link: str):
        return [(e, pt) for (l, pt), (_, e) in zip(self.end_points[i], self.share[i]) if l == link]

    def _link_bound(self, link: str, loaded: Sequence[int], free: Sequence[int]) -> Fraction:
        """The most a mobile link can add to the count, its chains `loaded` and any of
        `free` added: max over those completions with two chain ends or more (0 for a link
        not loaded yet, which may stay unloaded)."""
        fixed = [x for i in loaded for x in self._ends_at(i, link)]
        best = None if loaded else Fraction(0)
        free = list(free)
        if len(free) > 12:  # a bound without the subsets: every positive share, a turn
            extra = sum(max(Fraction(0), e) for i in free for e, _ in self._ends_at(i, link))
            return sum(e for e, _ in fixed) + extra + 1 - 3
        for mask in range(1 << len(free)):
            ends = fixed + [x for b, i in enumerate(free) if mask >> b & 1
                            for x in self._ends_at(i, link)]
            if len(ends) < 2:
                continue
            v = sum(e for e, _ in ends) + (len({pt for _, pt in ends}) == 1) - 3
            best = v if best is None or v > best else best
        return best if best is not None else Fraction(-10 ** 6)

    def bound(self, group: Sequence[int], free: set, outside: Sequence[int]) -> Fraction:
        """An upper bound of the count (μ + 2t − 3k + floating + turns) over every support
        that contains `group`, adds chains at its links only from `free`, and may add any
        of `outside` elsewhere; below 0, all of them are over-constrained."""
        links: Dict[str, List[int]] = {}
        for i in group:
            for l in dict.fromkeys(self.pool_ends[i]):
                links.setdefault(l, []).append(i)
        total = Fraction(self.mu) + (0 if self.base in links else 3)
        for l, loaded in links.items():
            if l == self.base:
                continue
            total += self._link_bound(l, loaded, [i for i in self.at[l] if i in free])
        total += sum(b for l, b in self.fresh.items() if l not in links)
        # The base: the shares of chains with both ends there, and a turn.
        base_pts = {pt for i in group for l, pt in self.end_points[i] if l == self.base}
        total += sum(e for i in group for l, e in self.share[i] if l == self.base)
        total += sum(max(Fraction(0), e) for i in outside for l, e in self.share[i]
                     if l == self.base)
        total += 1 if len(base_pts) <= 1 else 0
        return total

    def excess(self, group: Sequence[int]) -> int:
        """Equations beyond the freedom that the unloaded rest puts on the support (0 when
        it does not over-constrain it)."""
        points: Dict[str, set] = {}
        t = k = ft = 0
        for i in group:
            t += self.joints[i]
            k += self.interior[i]
            ft += self.turns[i]
            for link, pt in self.end_points[i]:
                points.setdefault(link, set()).add(pt)
        k += sum(1 for l in points if l != self.base)
        floating = 0 if self.base in points else 3
        ft += sum(1 for pts in points.values() if len(pts) == 1)
        return max(0, -(self.mu + 2 * t - 3 * k + floating + ft))


def _ordered(sups: Sequence[Support]) -> Tuple[Support, ...]:
    return tuple(sorted(sups, key=lambda s: (len(s.chains), s.order)))


def search_supports(mech: Mechanism, max_visits: Optional[int] = None, deadline=None,
                    count: bool = True) -> SupportSearch:
    """The candidate supports by structure, each once (connected sets of chains grown
    chain by chain from their first chain, as in Wernicke's ESU enumeration), pruned as
    they grow: a loaded link with one loaded chain end and no chain left to add there is
    never completed; and, with `count`, a partial support whose every completion the
    count says is over-constrained (`_Counter.bound` < 0) is not grown further. Each
    candidate is counted (`_Counter.excess`) before any symbolic work."""
    max_visits = MAX_VISITS if max_visits is None else max_visits
    deg = _degrees(mech)
    pool = [c for c in chains(mech) if all(l == mech.base or deg[l] >= 2 for l in c.ends)]
    base = mech.base
    mobile_ends = [[l for l in c.ends if l != base] for c in pool]
    at: Dict[str, List[int]] = {}
    for i, ends in enumerate(mobile_ends):
        for l in set(ends):
            at.setdefault(l, []).append(i)
    adj = [sorted({k for l in set(ends) for k in at[l] if k != i})
           for i, ends in enumerate(mobile_ends)]
    base_ends = [sum(l == base for l in c.ends) for c in pool]
    counter = _Counter(mech, pool)
    found: List[Support] = []
    over: List[Support] = []
    visits = [0]
    pruned = [0]

    class _Stop(Exception):
        pass

    def report(sub: List[int], degree: Dict[str, int], on_base: int):
        if on_base == 1 or any(d == 1 for d in degree.values()):
            # A loaded mobile link with one loaded chain end is not in equilibrium; a single
            # loaded joint on the base carries nothing (the base's reactions balance too:
            # a duplicate of the smaller support without that chain).
            return
        s = Support(tuple(pool[i] for i in sorted(sub)), tuple(sorted(sub)))
        (over if counter.excess(sub) else found).append(s)

    def extend(sub: List[int], members: set, near: set, ext: List[int], r: int,
               degree: Dict[str, int], on_base: int):
        visits[0] += 1
        if visits[0] > max_visits:
            raise _Stop
        if deadline is not None and visits[0] % 512 == 0:
            deadline.check("enumerating the supports")
        report(sub, degree, on_base)
        ext = list(ext)
        while ext:
            w = ext.pop()
            new_near = near | set(adj[w])
            exclusive = [u for u in adj[w] if u > r and u not in members and u not in near]
            child_ext = ext + [u for u in exclusive if u not in ext]
            child_degree = dict(degree)
            for l in mobile_ends[w]:
                child_degree[l] = child_degree.get(l, 0) + 1
            open_links = [l for l, d in child_degree.items() if d == 1]
            if any(not any(u in child_ext for u in at[l]) for l in open_links):
                continue  # a loaded link with one chain end can no longer get another
            if count:
                outside = [u for u in range(r + 1, len(pool)) if u not in new_near]
                if counter.bound(sub + [w], set(child_ext), outside + child_ext) < 0:
                    pruned[0] += 1
                    continue  # every completion over-constrained by the rest
            extend(sub + [w], members | {w}, new_near, child_ext, r, child_degree,
                   on_base + base_ends[w])

    complete = True
    try:
        for r in range(len(pool)):
            degree: Dict[str, int] = {}
            for l in mobile_ends[r]:
                degree[l] = degree.get(l, 0) + 1
            extend([r], {r}, set(adj[r]) | {r}, [u for u in adj[r] if u > r], r, degree,
                   base_ends[r])
    except _Stop:
        complete = False
    return SupportSearch(_ordered(found), _ordered(over), visits[0], complete, pruned[0])


def supports(mech: Mechanism, max_visits: Optional[int] = None) -> Tuple[Tuple[Support, ...], bool]:
    """All candidate supports (counted or not), smallest first; and whether the enumeration
    was complete."""
    s = search_supports(mech, max_visits, count=False)
    return s.candidates, s.complete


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
