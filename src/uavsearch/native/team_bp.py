"""Branch and price on the team's master: branching on which members see which element.

The set-packing master of :mod:`.team_lp` counts each element once, but its optimum mixes walks so that their
overlap costs nothing.  This tree removes mixtures by branching on a set ``S`` of members and an element ``e`` whose
coverage ``c_Se = sum_{W of S} a_eW x_W`` lies strictly between 0 and 1::

    "S sees e":          sum_{W of S} a_eW x_W + s_Se >= 1    (mu_Se >= 0; s_Se an artificial, cost 2 sum(w))
    "S does not see e":  every member of S avoids every (step, node) whose footprint holds e (its reach, eq. 12's r_vk)

Both are exact: in every team plan, either some member of ``S`` sees ``e`` or none does.  Both keep the pricing a
single aircraft's search: the first adds ``mu_Se`` to ``e``'s price for each member of ``S``, the second removes
states from their problems (:meth:`_Member.problem`).  At a node, for any prices ``0 <= pi <= w`` and ``mu >= 0``::

    node optimum <= B(pi, mu) = sum_e (w_e - pi_e) - sum_{(S,e) seen} mu_Se + sum_m P_m(pi + sum_{S containing m} mu_S.),

``P_m`` what bnb proves on ``m``'s node problem so priced (its optimum, or its bound when stopped), so every pricing
gives a valid bound of the node, as in :mod:`.team_lp`.

**Blocks.**  A node's master has one convexity row per *block* of members (``sum_{W of b} x_W = |b|``).  The tree
starts from the root's blocks, the groups of interchangeable aircraft (the grouped master of :mod:`.team_lp`), and
branches on a whole block while some block's coverage of an element is fractional below 1 (``S`` = the block):
both children stay symmetric in the block's members, so no child is a relabelled copy of its parent.  When every
block covers every element 0 times or at least once, and a block of two or more still mixes walks, the node splits
its blocks into single members (the mixture spread evenly over them) and branches on one member and one element
(``S = {m}``), as the first version of this tree did from the root (``branching="member"``, kept for the
ablation).  A node whose blocks are single members with coverages all 0 or 1, or whose blocks cover every element 0
or |b| times, is a leaf: each block's columns then see the same elements, so one column per member achieves the
node's LP value (separation relaxed).  Best-first: the tree's bound is the largest bound of a node still open (or
of a leaf), never below the plan given; separation is relaxed throughout, so it bounds the team optimum.

Columns are shared: a walk found for one member enters the master of every node for every block of interchangeable
members whose node problem allows it, and members whose node problems and prices coincide are priced once.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..defaults import TEAM_SMOOTHING
from .bounds import NEG
from .team_lp import _Group, check_master_args, groups_of, price_walk, team_lp_bound
from .walk_lp import MasterResult, WalkMaster, generate

#: a coverage within this of 0 or 1 is integral (no branching on it)
INTEGRAL = 1e-6
#: the artificial of a "sees" row costs this many times the map's mass (more than any plan can gain)
ARTIFICIAL_COST = 2.0
#: how the tree branches: on blocks of interchangeable members first, then on single members (the default), or on
#: single members from the root (the first version, kept for the ablation)
BRANCHINGS = ("group", "member")
#: a node whose support allows at most this many choices of one column per member is checked for a plan of those
#: columns worth the node's LP value (then it is closed: its LP value is its optimum)
SUPPORT_CHOICES = 5_000


@dataclass
class TeamBPResult(MasterResult):
    """The tree (fields of :class:`~.walk_lp.MasterResult`: ``bound`` on the team optimum, separation relaxed;
    ``lp_value`` the root master's; ``converged`` when the tree closed: no node open above the plan given;
    ``iterations`` the column generation's, over all nodes): ``root_bound``; ``nodes`` processed, ``open`` still
    open (their bounds in ``bound``), ``leaves`` closed by integral coverage; ``depth`` the deepest node;
    ``pricing`` bnb's solves; ``branchings``: how many nodes branched on a block of several members (``group``),
    on one member (``member``), split their blocks (``splits``), and were closed by a plan of their support's
    columns (``support_leaves``, :func:`support_value`); ``trace``: ``(seconds, tree bound)`` after
    each node."""

    root_bound: float
    nodes: int
    open: int
    leaves: int
    depth: int
    pricing: dict
    branchings: dict = field(default_factory=dict)
    trace: list = field(repr=False, default_factory=list)

    @property
    def gap(self) -> float:
        """``(bound - value) / value``: the certified relative gap of the plan given (inf without one)."""
        return (self.bound - self.value) / self.value if self.value > 0 else np.inf

    def record(self) -> dict:
        """The result as the ``team_bp`` record of a solve's JSON (docs/results-format.md)."""
        return {"bound": self.bound, "root_bound": self.root_bound, "closed": self.converged, "nodes": self.nodes,
                "open": self.open, "leaves": self.leaves, "depth": self.depth, "iterations": self.iterations,
                "columns": self.columns, "seconds": self.seconds, "plan_value": self.value, "gap": self.gap,
                "pricing": self.pricing, "branchings": self.branchings}


class _Member(_Group):
    """One member's pricing problem at a node: its problem with the forbidden elements' states removed (the rest,
    ``rep``, ``idx`` and ``seen``, as a group of one of :mod:`.team_lp`)."""

    def __init__(self, team, j: int, group: int) -> None:
        super().__init__(team, [j])
        self.group = group
        self.local = np.full(team.num_elements, -1, dtype=np.int64)      # shared element -> member element
        self.local[self.idx] = np.arange(self.idx.size)
        self.by_element = [L.tocsr() for L in self.rep.elements.location]
        self._problems: dict = {}

    def problem(self, forbid: frozenset):
        """``(problem, StateBound)`` of this member with every (step, node) that sees an element of ``forbid``
        removed from its reach (``None`` when no walk is left); built once per set."""
        from .bounds import StateBound

        if forbid not in self._problems:
            p = self.rep
            if forbid:
                reach = np.array(p.reach, dtype=bool, copy=True)
                for e in forbid:
                    i = self.local[e]
                    if i < 0:
                        continue
                    for k, L in enumerate(self.by_element):
                        reach[k, L.indices[L.indptr[i]:L.indptr[i + 1]]] = False
                p = replace(p, reach=reach, structure=replace(p.structure, reach=reach))
            self._problems[forbid] = (p, StateBound(p)) if p.structure.has_walk else None
        return self._problems[forbid]

    def at_node(self, forbid: frozenset, q: np.ndarray):
        """The node problem on the map ``q`` (shared prices) and its operators, or None."""
        built = self.problem(forbid)
        if built is None:
            return None
        p, sb = built
        return self.priced(q, p), sb.with_weights(q[self.idx])


class _NodeMaster(WalkMaster):
    """The master at a node: one convexity row per block of members, then a "sees" row per ``(members, element)``
    decided so (with its artificial), then the element rows of :class:`~.walk_lp.WalkMaster`.  A column of a block
    enters the "sees" rows of the member sets that hold the block."""

    def __init__(self, w: np.ndarray, blocks: tuple, sees: tuple) -> None:
        super().__init__(w, [len(b) for b in blocks])
        self.blocks, self.sees = blocks, sees
        h, inf = self.h, self._inf
        for _ in sees:
            h.addRow(1.0, inf, 0, np.zeros(0, dtype=np.int32), np.zeros(0))
        for i in range(len(sees)):                # the artificials: cost ARTIFICIAL_COST in the master's units
            h.addCol(ARTIFICIAL_COST, 0.0, 1.0, 1, np.array([self.base + i], dtype=np.int32), np.array([1.0]))
            self.n_cols += 1
        self._sees_of = [[(self.base + i, e) for i, (S, e) in enumerate(sees) if set(b) <= set(S)] for b in blocks]
        self.base += len(sees)

    def _extra_rows(self, block, idx, coef):
        seen = set(idx.tolist())
        rows = [row for row, e in self._sees_of[block] if e in seen]
        return np.asarray(rows, dtype=np.int64), np.ones(len(rows))

    def solve(self):
        value, pi, x = super().solve()
        G = len(self.sizes)
        dual = np.asarray(self.h.getSolution().row_dual)[G:G + len(self.sees)]
        # a >= row of a minimisation has a dual >= 0: the price of seeing e for S
        mu = np.maximum(dual, 0.0) * self.scale
        return value, np.concatenate([pi, mu]), x


class _Prices:
    """What :func:`~.walk_lp.generate` sees of a node master: the prices ``[pi; mu]`` and their caps ``[w; M]``."""

    def __init__(self, master: _NodeMaster) -> None:
        self.master = master
        self.w = np.concatenate([master.w, np.full(len(master.sees), ARTIFICIAL_COST * master.scale)])

    def solve(self):
        return self.master.solve()

    def clip(self, prices: np.ndarray) -> np.ndarray:
        return np.minimum(prices, self.w)


@dataclass(order=True)
class _Node:
    key: float                                    # -bound: the heap pops the largest bound first
    serial: int
    forbid: tuple = field(compare=False)          # per member: the elements it must not see
    sees: tuple = field(compare=False)            # (members, element): some member of the set must see the element
    prices: np.ndarray = field(compare=False, repr=False)
    depth: int = field(compare=False, default=0)
    blocks: tuple = field(compare=False, default=())   # the members of each convexity row

    @property
    def bound(self) -> float:
        return -self.key


def support_value(blocks: tuple, columns, x: np.ndarray, w: np.ndarray, sees: tuple,
                  limit: int = SUPPORT_CHOICES) -> float | None:
    """The best value of a plan of the master's support columns, ``|b|`` of block ``b``'s (separation relaxed), that
    meets the node's "sees" rows; ``None`` when there are more than ``limit`` choices.  When it equals the node's LP
    value, the node's optimum is its LP value, whatever the mixture: the node is a leaf."""
    from itertools import combinations_with_replacement, product
    from math import comb

    E = w.size
    support = [[] for _ in blocks]
    for xj, (b, idx) in zip(x, columns):
        if xj > 1e-9:
            support[b].append(idx)
    if any(not s for s in support):
        return None
    if np.prod([float(comb(len(s) + len(b) - 1, len(b))) for s, b in zip(support, blocks)]) > limit:
        return None
    seen = [np.zeros((len(s), E), dtype=bool) for s in support]
    for b, s in enumerate(support):
        for i, idx in enumerate(s):
            seen[b][i, idx] = True
    choices = [list(combinations_with_replacement(range(len(s)), len(b))) for s, b in zip(support, blocks)]
    best = -np.inf
    for pick in product(*choices):
        # per member, the columns it flies (a block's members take its picked columns in order)
        flown = {}
        for b, cols in enumerate(pick):
            for j, c in zip(blocks[b], cols):
                flown[j] = seen[b][c]
        if any(not any(flown[j][e] for j in S) for S, e in sees):
            continue
        cover = np.logical_or.reduce(list(flown.values()))
        best = max(best, float(w[cover].sum()))
    return best


def team_bp_bound(team, plan=None, time_limit: float | None = None, rel_tol: float = 1e-6,
                  smoothing: float = TEAM_SMOOTHING, max_nodes: int = 100_000, pricing_gap: float = 0.0,
                  branching: str = "group") -> TeamBPResult:
    """Branch and price on the team's master (module docstring), best first, within ``time_limit``.

    ``plan``: a known plan's walks, per member ``[(k, model index)]`` (the first columns, and the value the tree
    prunes against and whose gap the bound certifies).  ``branching``: ``"group"`` (blocks of interchangeable
    members first) or ``"member"`` (single members from the root).  The bound is valid however the run ends.
    """
    from .. import validate

    time_limit, rel_tol, smoothing, pricing_gap, plan = check_master_args(team, time_limit, rel_tol, smoothing,
                                                                          pricing_gap, plan)
    max_nodes = validate.integer("max_nodes", max_nodes, 1, 10**7)
    branching = validate.choice("branching", branching, BRANCHINGS)
    t0 = time.perf_counter()
    w = np.asarray(team.weights, dtype=np.float64)
    E, n = w.size, len(team.members)
    groups = groups_of(team)                          # per group of alike aircraft: its members
    members = [None] * n
    for gi, g in enumerate(groups):
        for j in g:
            members[j] = _Member(team, j, gi)
    singles = tuple((j,) for j in range(n))
    pool: dict = {}                                   # (group, walk) -> the elements it sees
    counts = {"group": 0, "member": 0, "splits": 0, "support_leaves": 0}

    def left() -> float | None:
        return None if time_limit is None else time_limit - (time.perf_counter() - t0)

    def expired() -> bool:
        return time_limit is not None and left() <= 0

    value = NEG
    if plan is not None:
        cover = np.zeros(E, dtype=bool)
        for j, path in enumerate(plan):
            walk = tuple((k, int(team.members[j].nodes[v])) for k, v in path if k > 0)
            idx = members[j].seen(walk)
            cover[idx] = True
            pool[(members[j].group, walk)] = idx
        value = float(w[cover].sum())

    def search(j: int, node: _Node, q: np.ndarray, cache: dict):
        """Member ``j``'s pricing at ``node`` on the shared prices ``q`` (members alike share one solve):
        ``(proved bound, walks)``, ``(-inf, [])`` when ``j`` has no walk left."""
        m = members[j]
        forbid = node.forbid[j]
        mine = [(e, float(q[E + i])) for i, (S, e) in enumerate(node.sees) if j in S]
        key = (m.group, forbid, tuple(sorted(mine)))
        if key not in cache:
            qj = q[:E].copy()
            for e, mu in mine:
                qj[e] += mu
            priced = m.at_node(forbid, qj)
            if priced is None:
                cache[key] = (-np.inf, [])
            else:
                cache[key] = price_walk(priced[0], priced[1], left(), pricing_gap, stats)
        return cache[key]

    def add_to(master: _NodeMaster, node: _Node, group: int, walk, idx) -> bool:
        """Add the walk of alike group ``group`` to every block of ``node`` in that group that may fly it (a block's
        members share their forbidden elements)."""
        added = False
        for b, block in enumerate(node.blocks):
            forbid = node.forbid[block[0]]
            if members[block[0]].group != group or (forbid and not forbid.isdisjoint(idx.tolist())):
                continue
            added |= master.add(b, walk, idx, np.ones(idx.size), list(walk))
        return added

    def process(node: _Node):
        """Column generation at ``node``: ``("infeasible", None)`` when a member has no walk left there,
        ``("stopped", None)`` when the limit came before every block had a column, else ``("done", (generation,
        master))``."""
        master = _NodeMaster(w, node.blocks, node.sees)
        for (group, walk), idx in pool.items():
            add_to(master, node, group, walk, idx)
        have = {c[0] for c in master.columns}
        for b, block in enumerate(node.blocks):       # a block without a column: its best walk at the node
            if b in have:
                continue
            j = block[0]
            ub, walks = search(j, node, node.prices, {})
            if ub == -np.inf:
                return "infeasible", None
            for walk in walks:
                idx = members[j].seen(walk)
                pool.setdefault((members[j].group, walk), idx)
                add_to(master, node, members[j].group, walk, idx)
            have = {c[0] for c in master.columns}
            if b not in have:
                return "stopped", None                # stopped before it found a walk: the node stays open
        cap = _Prices(master)

        def price(q):
            q = np.minimum(np.maximum(q, 0.0), cap.w)
            total = float((w - q[:E]).sum() - q[E:].sum())
            cache, new = {}, []
            for block in node.blocks:                 # a block's members share their node problem and prices
                ub, walks = search(block[0], node, q, cache)
                if ub == -np.inf:
                    return -np.inf, []
                total += len(block) * ub
                new += [(members[block[0]].group, walk) for walk in walks]
            return total, new

        def add(col) -> bool:
            group, walk = col
            idx = pool.setdefault(col, members[groups[group][0]].seen(walk))
            return add_to(master, node, group, walk, idx)

        g = generate(cap, price, add, node.bound, node.prices, rel_tol, smoothing, 10_000, expired, floor=value,
                     t0=t0)
        return "done", (g, master)

    def coverage(x, columns, blocks: int) -> np.ndarray:
        """``(blocks, E)``: how much of each block's weight sees each element."""
        cov = np.zeros((blocks, E))
        for xj, (b, idx) in zip(x, columns):
            if xj > 1e-12:
                cov[b, idx] += xj
        return cov

    def most_fractional(cov: np.ndarray, blocks: tuple, node: _Node):
        """The (block, element) of the largest weighted coverage strictly between 0 and 1 not yet decided."""
        frac = np.minimum(cov, 1.0 - cov)
        frac[frac <= INTEGRAL] = 0.0
        score = frac * w[None, :]
        for b, block in enumerate(blocks):
            for e in node.forbid[block[0]]:
                score[b, e] = 0.0
            for S, e in node.sees:
                if set(S) <= set(block):
                    score[b, e] = 0.0
        b, e = np.unravel_index(int(np.argmax(score)), score.shape)
        return (int(b), int(e)) if score[b, e] > 0 else None

    def branch(cov: np.ndarray, node: _Node):
        """``(children's blocks, members decided, element)``: on a block of ``node`` while one covers an element
        fractionally below 1, else on one member of the blocks split (the mixture spread evenly); None: a leaf."""
        grouped = any(len(b) > 1 for b in node.blocks)
        if branching == "group" or not grouped:
            choice = most_fractional(cov, node.blocks, node)
            if choice is not None:
                counts["group" if len(node.blocks[choice[0]]) > 1 else "member"] += 1
                return node.blocks, node.blocks[choice[0]], choice[1]
        if not grouped:
            return None
        split = np.zeros((n, E))
        for b, block in enumerate(node.blocks):
            split[list(block)] = cov[b] / len(block)
        choice = most_fractional(split, singles, node)
        if choice is None:
            return None
        counts["splits"] += 1
        counts["member"] += 1
        return singles, (choice[0],), choice[1]

    def plan_of_support(blocks, columns, x, lp: float, sees) -> bool:
        """Whether a plan of the support's columns is worth the node's LP value ``lp`` (:func:`support_value`)."""
        v = support_value(blocks, columns, x, w, sees)
        if v is None or v < lp - rel_tol * abs(lp):
            return False
        counts["support_leaves"] += 1
        return True

    def settle(node: _Node, bound: float, converged: bool, lp: float, x, columns, prices) -> None:
        """Close ``node`` as a leaf at ``bound`` (its support holds a plan worth its LP value ``lp``, or none of its
        coverages is fractional), or push its children."""
        nonlocal leaves, closed_bound
        if (converged and plan_of_support(node.blocks, columns, x, lp, node.sees)) \
                or not children(node, bound, coverage(x, columns, len(node.blocks)), prices):
            leaves += 1
            closed_bound = max(closed_bound, bound)

    def prunable(bound: float) -> bool:
        return bound <= value + rel_tol * abs(value) if np.isfinite(value) else False

    def children(node: _Node, bound: float, cov: np.ndarray, prices: np.ndarray) -> bool:
        """Push the two children of ``node`` on the heap (False: no fractional coverage, a leaf)."""
        nonlocal serial
        choice = branch(cov, node)
        if choice is None:
            return False
        blocks, S, e = choice
        forbid = tuple(f | {e} if i in S else f for i, f in enumerate(node.forbid))
        serial += 1
        heapq.heappush(heap, _Node(-bound, serial, forbid, node.sees, prices.copy(), node.depth + 1, blocks))
        serial += 1
        heapq.heappush(heap, _Node(-bound, serial, node.forbid, node.sees + ((S, e),), np.append(prices, 0.0),
                                   node.depth + 1, blocks))
        return True

    # the root is the grouped master of team_lp (one convexity row per group of interchangeable aircraft): the same
    # LP as one row per member, which converges far slower when five aircraft are alike
    root = team_lp_bound(team, time_limit=left(), rel_tol=rel_tol, smoothing=smoothing, plan=plan,
                         pricing_gap=pricing_gap)
    stats = dict(root.pricing)
    for group, idx, walk in root.columns_found:
        pool.setdefault((group, walk), idx)
    root_bound, root_lp, processed, leaves, iterations, depth = root.bound, root.lp_value, 1, 0, root.iterations, 0
    serial = 0
    heap: list = []
    # what the tree closed without proving below the plan: leaves (their LP values) and nodes pruned within the
    # tolerance (their bounds), so the bound reported is a bound exactly
    closed_bound = NEG
    trace: list = [(time.perf_counter() - t0, max(root_bound, value))]
    top = _Node(-root_bound, serial, tuple(frozenset() for _ in range(n)), (), w.copy(), 0,
                tuple(tuple(g) for g in groups))
    current = None
    if root_bound == -np.inf or prunable(root_bound):
        closed_bound = max(closed_bound, root_bound)
    elif not root.converged and expired():
        current = top
    else:
        settle(top, root_bound, root.converged, root.lp_value, root.x, [(c[0], c[1]) for c in root.columns_found],
               root.prices)
    while heap and processed < max_nodes and not expired():
        node = heapq.heappop(heap)
        if prunable(node.bound):                      # best first: every node left is below the plan too
            closed_bound = max(closed_bound, node.bound)
            heap = []
            break
        what, out = process(node)
        processed += 1
        depth = max(depth, node.depth)
        if what == "infeasible":
            continue
        if what == "stopped":
            current = node
            break
        g, master = out
        iterations += g.iterations
        bound = min(node.bound, g.bound)
        if prunable(bound):
            closed_bound = max(closed_bound, bound)
            continue
        if not g.converged and expired():             # stopped at the limit: open at its bound
            current = replace(node, key=-bound)
            break
        # converged (or no new column: the bound is still valid): branch on the most fractional coverage
        settle(node, bound, g.converged, g.lp, g.x, [(c[0], c[1]) for c in master.columns],
               g.prices[:E + len(node.sees)])
        trace.append((time.perf_counter() - t0, max([value, closed_bound] + [nd.bound for nd in heap])))
    open_nodes = [*heap, *([current] if current is not None else [])]
    bound = max([value, closed_bound] + [nd.bound for nd in open_nodes])
    return TeamBPResult(bound=float(bound), lp_value=float(root_lp), converged=not open_nodes, iterations=iterations,
                        columns=len(pool), seconds=time.perf_counter() - t0, value=value,
                        root_bound=float(root_bound), nodes=processed, open=len(open_nodes), leaves=leaves,
                        depth=depth, pricing=stats, branchings=dict(counts), trace=trace)


__all__ = ["BRANCHINGS", "TeamBPResult", "team_bp_bound"]
