"""Native exact solver for a team: branch and bound over the aircraft's waypoints, one aircraft after another.

The search fixes aircraft 1's walk waypoint by waypoint, then aircraft 2's on what aircraft 1 left, and so
on; a node is a prefix of the team plan.  Its bound is::

    value so far + (the current aircraft's longest path from its state, on the mass still uncovered)
                 + sum over the aircraft still to plan of their longest paths from their roots

each path the pairwise-overlap DP of :class:`~uavsearch.native.bounds.StateBound`.  Summing them
counts mass two aircraft could both reach twice; **Lagrangian prices** remove that overlap.  With
``z_e <= sum_m c^m_e`` dualised by prices ``0 <= lam_e <= u_e`` (``u`` the uncovered weights)::

    team optimum <= sum_e (u_e - lam_e) + sum_m max_{walk of m} sum_e lam_e c^m_e

and every member's term is a longest path priced with ``lam`` (the single-aircraft bound with weights
``lam``).  ``lam = u`` is the plain sum; a subgradient method at the root lowers the price of the mass the
members' best walks share (and that a walk sees twice), and every node uses ``min(lam, u)``.  The node
bound is the smaller of the plain and the priced one.

* The bound of the aircraft still to plan is computed lazily: a node first tries its parent's (larger,
  still valid, since the prices ``min(lam, u)`` only fall down the tree) value and recomputes only when
  that does not prune.
* Where the prices are used: by default (``price_search="roots"``) for the root bound and aircraft 1's
  roots only; below them the plain bound, capped by the root's priced one, is searched, since with the
  coverage order the priced DPs cost more than they prune (dense-0 K = 10: 84k nodes in 23 s against 79k
  in 36 s with prices everywhere, ``price_search="all"``).  Optionally (``node_price_depth``) a few more
  subgradient steps at the first waypoints re-split the prices for the subtree (its DP walks are offered
  as plans); below, the subtree keeps them, and the stale-bound rule above holds again.
* Searched aircraft by aircraft, not step by step: interleaving the aircraft by time, measured on dense-0
  (two fixed wings), took 17.0k nodes (6.3 s) at K = 6 and 156k (56 s) at K = 8, against 1.2k (4.0 s)
  and 9.2k (11.7 s) here, because the second aircraft's ~100 free-start roots are then branched on before
  the first aircraft's walk has told the bound which mass is left.
* Symmetry: interchangeable aircraft (same platform and start) fly walks whose roots ``(k0, v, h)`` are in
  order, which keeps one of the two mirror images of every plan.
* A free start at ``k0 >= 2`` is skipped when every first move has more predecessors than there are other
  aircraft (:meth:`TeamBranchAndBound._dominated`): prepending one keeps the plan feasible, separation
  included, and covers a superset.
* Separation: a child on a (step, node) another aircraft occupies is not generated; the bounds ignore it
  (a relaxation).
* Incumbent: the sequential heuristic's plan (:func:`uavsearch.solvers.team.sequential`), then every
  completed plan the search reaches.  Time limit: the incumbent with status ``feasible`` and the largest
  bound of a subtree not explored; never ``optimal``.
"""

from __future__ import annotations

import time

import numpy as np

from ..problem.kinematics import NO_HEADING, turn_allowed
from .bounds import NEG, NoStep, StepSize, subgradient
from .parallel import DepthFirstSearch, SearchTimeout
from .search import NODE_PRICE_RULE, BranchAndBound, CompiledSearch, KeptRewards


def interchangeable(a, b) -> bool:
    """Two members whose problems are the same (platform and start): their walks may be swapped."""
    return a.scenario.platform == b.scenario.platform and a.start == b.start and a.K == b.K


class _Member:
    """One aircraft's precomputed pieces: its bound operators, its root states and the element map."""

    def __init__(self, problem, idx: np.ndarray, n_team: int, separation: bool) -> None:
        self.p = problem
        self.solo = BranchAndBound(problem, lagrangian_iterations=0)   # moves, DP walks, starts
        self.bm = self.solo.bm
        self.idx = idx
        self.fixed = self.bm.fixed
        self.k_from = 0 if problem.start_nodes is not None else 1
        roots = [s for s in self.solo._starts() if not self._dominated(*s, n_team, separation)]
        roots.sort()                                  # the symmetry order: (k0, v, h)
        self.roots = roots
        self.rk = np.array([r[0] for r in roots], dtype=np.int64)
        self.rv = np.array([r[1] for r in roots], dtype=np.int64)
        self.rh = np.array([r[2] if self.fixed else 0 for r in roots], dtype=np.int64)
        self.lattice = problem.nodes
        self.root_lattice = problem.nodes[self.rv] if len(roots) else np.empty(0, dtype=np.int64)
        self.kept: KeptRewards | None = None     # set by keep_rewards (the compiled team search)
        self.local: np.ndarray | None = None     # shared element -> this aircraft's (-1: not seen by it)

    def _dominated(self, k0: int, v: int, h: int, n_team: int, separation: bool) -> bool:
        """A free start at ``k0 >= 2`` whose every first move has more preceding nodes than other aircraft.

        Prepending a waypoint at ``k0 - 1`` keeps the walk feasible and covers a superset; the other
        aircraft occupy at most ``n_team - 1`` nodes at that step, so one predecessor stays free.
        """
        p = self.p
        if p.start_nodes is not None or k0 < 2:
            return False
        need = n_team if separation else 1
        reach = p.reach[k0 - 2]
        nbr = p.structure.neighbours
        if not self.fixed:
            preds = int(reach[v]) + sum(int(reach[u]) for u in nbr[v] if u >= 0)   # hover or move in
            return preds >= need
        for _, h1 in self.bm.moves(v, NO_HEADING):
            preds = 0
            for h0 in range(6):
                u = nbr[v, (h0 + 3) % 6]
                if u >= 0 and reach[u] and turn_allowed(h0, h1, self.bm.turns):
                    preds += 1
            if preds < need:
                return False
        return True

    def keep_rewards(self, weights: np.ndarray, n_shared: int) -> None:
        """Keep this aircraft's rewards up to date element by element (:class:`~uavsearch.solvers.bnb.KeptRewards`)
        instead of a matrix product per bound; ``weights`` are the shared weights."""
        self.kept = KeptRewards(self.bm, weights[self.idx])
        self.local = np.full(n_shared, -1, dtype=np.int64)
        self.local[self.idx] = np.arange(self.idx.size)

    def covered(self, shared_ids: np.ndarray, sign: int) -> None:
        """Shared elements became covered (``sign = 1``) or uncovered (``-1``)."""
        if self.kept is not None and shared_ids.size:
            ids = self.local[shared_ids]
            self.kept.update(ids[ids >= 0], sign)

    def plain_root_values(self, u: np.ndarray) -> np.ndarray:
        """The bound of each root on the uncovered shared weights ``u`` (kept rewards where there are)."""
        if self.kept is None:
            return self.root_values(u[self.idx])[0]
        V, r = self.kept.all_to_go()
        if self.k_from == 0:                           # a start state: its one root's best first move
            v0, h0 = int(self.rv[0]), int(self.rh[0])
            best = max((r[0, v2] + V[1, v2, h2 if self.fixed else 0] for v2, h2 in self.bm.moves(v0, h0)),
                       default=NEG)
            return np.array([best])
        return self.bm.root_values(V, r, self.rk, self.rv, self.rh)

    def plain_value_to_go(self, u: np.ndarray, k: int, v: int):
        """``(V, r)`` on the uncovered shared weights ``u`` for a walk in ``v`` at step ``k``."""
        if self.kept is None:
            return self.bm.value_to_go(u[self.idx], k + 1)
        return self.kept.value_to_go(k, v)

    def root_values(self, weights: np.ndarray, overlaps: bool = False):
        """``(values, V, r)``: the bound of each root (in symmetry order) for these member weights; with
        ``overlaps``, ``(values, V, r, ov)`` (for :meth:`StateBound.argmax_walk`)."""
        V, r, ov = self.bm.value_to_go(weights, self.k_from, overlaps=True)
        vals = self.bm.root_values(V, r, self.rk, self.rv, self.rh)
        return (vals, V, r, ov) if overlaps else (vals, V, r)


class TeamBranchAndBound(DepthFirstSearch):
    INCUMBENT = "best_paths"             # what a parallel worker sends back with its value

    def __init__(self, team, time_limit: float | None = None,
                 rel_gap: float = 0.0, lagrangian_iterations: int = 40, priced: bool = True,
                 symmetry: bool | str = True, node_price_depth: int = -1, node_price_iterations: int = 5,
                 price_search: str = "roots", compiled: bool | None = None) -> None:
        self.team = team
        self.sep = team.separation and team.same_lattice
        n = len(team.members)
        self.members = [_Member(m, idx, n, self.sep) for m, idx in zip(team.members, team.member_elements)]
        self.n, self.K = n, team.K
        self.w = team.weights
        self.E = self.w.size
        self.eps = 1e-13 * max(float(self.w.sum()), 1e-300)
        self.counts = np.zeros(self.E, dtype=np.int32)
        self.occupied: set[tuple[int, int]] = set()          # (step, lattice node) of the aircraft planned so far
        # symmetry between interchangeable aircraft: "roots" orders their roots (twin[j]: aircraft j may be
        # swapped with j - 1, so its root comes no earlier); "coverage" makes aircraft 1 the one that covers
        # most on its own, so the plan is worth at most n times aircraft 1's walk alone
        if symmetry not in (True, False, "roots", "coverage"):
            raise ValueError(f"symmetry={symmetry!r}")
        swappable = [interchangeable(team.members[j - 1], team.members[j]) for j in range(1, n)]
        if symmetry is True:             # the stronger rule where it applies (dense-0 K = 8: 7.6k against 17.8k nodes)
            symmetry = "coverage" if n > 1 and all(swappable) else "roots"
        self.twin = [False] + [symmetry == "roots" and t for t in swappable]
        self.coverage_order = symmetry == "coverage" and n > 1 and all(swappable)
        self.root_pos = [0] * n                             # each aircraft's root position in its order
        self.lam = self.w.copy()
        self.lagrangian_iterations = lagrangian_iterations
        self.priced = priced
        if price_search not in ("all", "roots"):
            raise ValueError(f"price_search={price_search!r}")
        self.price_search = price_search
        self.node_price_depth = node_price_depth if priced else 0
        self.node_price_iterations = node_price_iterations
        self.time_limit = time_limit
        self.rel_gap = rel_gap
        self.paths: list[list[tuple[int, int]]] = [[] for _ in range(n)]
        self.best_value = NEG
        self.best_paths: list[list[tuple[int, int]]] | None = None
        self.nodes = 0
        self.tail_recomputed = 0
        self.pending: list[list[float]] = []
        self.t0 = time.perf_counter()
        # the last aircraft's search on the map the others left is the single-aircraft search, compiled
        # (bnb.CompiledSearch) where numba is there and that aircraft is bounded plainly (not priced)
        last = self.members[-1].bm
        if compiled is None:
            compiled = last.compiled
        elif compiled and not last.compiled:
            raise ValueError("the compiled search needs numba")
        self.compiled = compiled
        self._last_search = None
        if compiled:
            for m in self.members:
                m.keep_rewards(self.w, self.E)

    # -- coverage bookkeeping over the shared elements ----------------------------------------------------------
    def _add(self, j: int, k: int, v: int) -> float:
        m = self.members[j]
        idx = m.idx[m.bm.seen(k, v)]
        fresh = idx[self.counts[idx] == 0]
        gain = float(self.w[fresh].sum())
        self.counts[idx] += 1
        if self.compiled:
            for mm in self.members:
                mm.covered(fresh, 1)
        if self.sep:
            self.occupied.add((k, int(m.lattice[v])))
        return gain

    def _remove(self, j: int, k: int, v: int) -> None:
        m = self.members[j]
        idx = m.idx[m.bm.seen(k, v)]
        self.counts[idx] -= 1
        if self.compiled:
            freed = idx[self.counts[idx] == 0]
            for mm in self.members:
                mm.covered(freed, -1)
        if self.sep:
            self.occupied.discard((k, int(m.lattice[v])))

    def _uncovered(self) -> np.ndarray:
        return np.where(self.counts == 0, self.w, 0.0)

    def _weights(self):
        """The plain weights ``u`` and, when priced, ``(min(lam, u), sum(u - min(lam, u)))``; ``u`` is ``None``
        when the plain bounds come from the kept rewards and no prices are used."""
        if not self.priced:
            return (None if self.compiled else self._uncovered()), None
        u = self._uncovered()
        lam = np.minimum(self.lam, u)
        return u, (lam, float((u - lam).sum()))

    def offer(self, paths, value: float | None = None) -> None:
        if value is None:
            value = self._paths_value(paths)
        if value > self.best_value + 1e-2 * self.eps:
            self.best_value, self.best_paths = value, [list(p) for p in paths]
            self._publish(value)

    def _paths_value(self, paths) -> float:
        cover = np.zeros(self.E, dtype=bool)
        for m, path in zip(self.members, paths):
            for k, v in path:
                if k > 0:
                    cover[m.idx[m.bm.seen(k, v)]] = True
        return float(self.w[cover].sum())

    # -- the bound of the aircraft still to plan ------------------------------------------------------------------
    def _tail(self, j: int, weights: np.ndarray, upto: int | None = None, plain: bool = False) -> float:
        """Sum over aircraft ``j+1..n`` of their best root bound for these (shared) weights, the roots of
        aircraft ``0..upto`` (default ``j``) fixed; ``plain``: the weights are the uncovered ones."""
        total = 0.0
        upto = j if upto is None else upto
        for jj in range(j + 1, self.n):
            m = self.members[jj]
            vals = m.plain_root_values(weights) if plain else m.root_values(weights[m.idx])[0]
            lo = self._min_root(jj, upto=upto)
            best = vals[lo:].max(initial=NEG)
            if best == NEG:
                return NEG
            total += best
        return total

    def _min_root(self, jj: int, upto: int) -> int:
        """The first root position aircraft ``jj`` may take given the roots of aircraft ``0..upto`` fixed."""
        lo = 0
        while jj > 0 and self.twin[jj] and jj - 1 > upto:
            jj -= 1                      # a chain of twins: no earlier than the last fixed one's root
        if jj > 0 and self.twin[jj] and jj - 1 <= upto:
            lo = self.root_pos[jj - 1]
        return lo

    def _bounds(self, j: int):
        """Fresh (plain, priced) tails for aircraft after ``j`` at the current coverage."""
        u, pr = self._weights()
        plain = self._tail(j, u, plain=True)
        if pr is None:
            return plain, None
        lam, const = pr
        return plain, const + self._tail(j, lam)

    # -- root prices ------------------------------------------------------------------------------------------------
    def _tighten_prices(self) -> None:
        """Subgradient steps on ``lam`` at the root against the incumbent (Polyak step)."""
        if not self.priced or self.lagrangian_iterations <= 0:
            return
        def evaluate(lam):
            b = float((self.w - lam).sum())
            g = -(lam < self.w * (1 - 1e-12)).astype(np.float64)
            paths = []
            for m in self.members:
                vals, V, r, ov = m.root_values(lam[m.idx], overlaps=True)
                if not vals.size or vals.max() == NEG:
                    raise NoStep
                i = int(np.argmax(vals))
                b += float(vals[i])
                k0, v, h = m.roots[i]
                # the DP's own maximiser: its pairwise count is the member's part of the subgradient
                path = m.bm.argmax_walk(V, r, ov, k0, v, h, [(k0, v)] if k0 > 0 else [])
                if path is None:
                    raise NoStep
                paths.append(path)
                g[m.idx] += m.bm.runs(path)       # idx is one-to-one
            self._offer_if_feasible(paths)
            return b, g, None

        _, self.lam, _, _ = subgradient(self.lam.copy(), self.w, evaluate, StepSize(), self.lagrangian_iterations,
                                        10 * self.eps, lambda: self.best_value,
                                        lambda b, _best: b - self.best_value <= 10 * self.eps)

    def _offer_if_feasible(self, paths) -> None:
        if self.sep:
            seen = set()
            for m, path in zip(self.members, paths):
                for k, v in path:
                    key = (k, int(m.lattice[v]))
                    if k > 0 and key in seen:
                        return
                    seen.add(key)
        self.offer(paths)

    # -- search -------------------------------------------------------------------------------------------------------
    def prepare(self) -> list:
        """The root work: prices, root bounds, and aircraft 1's roots ``(bound, position, k0, v, h)``, best first."""
        self.t0 = time.perf_counter()
        u, pr = self._weights()
        self.plain_root_bound = self._tail(-1, u, plain=True)
        self._tighten_prices()
        plain, priced = self._bounds(-1)
        self.root_bound = plain if priced is None else min(plain, priced)
        roots = self._member_children(0, 0.0)
        if self.priced and self.price_search == "roots":
            # below aircraft 1's roots the plain bound, capped by the root's priced one, is searched: with the
            # coverage order the priced DPs cost more than they prune there (dense-0 K = 8: 7.6k nodes in 3.6 s
            # priced, 7.9k in 1.9 s plain)
            self.priced = False
        return roots

    def search_roots(self, roots: list) -> None:
        """Search these roots of aircraft 1 (all of them, or one a parallel worker took)."""
        self._search_children(0, 0.0, roots)

    def _start_member(self, j: int, value: float, cap: float = np.inf) -> None:
        """Branch over aircraft ``j``'s roots (its walk's first state) with the prefix fixed so far."""
        if j == self.n:
            self.offer(self.paths, value)
            return
        children = [(min(cap, b), *rest) for b, *rest in self._member_children(j, value)]
        if j == self.n - 1 and self.compiled and not self.priced:
            self._search_last(j, value, children)
        else:
            self._search_children(j, value, children)

    def _search_last(self, j: int, value: float, children: list) -> None:
        """The last aircraft's search, compiled: the single-aircraft search from its roots on the coverage the
        others left, its waypoints on the others' (step, node) pairs forbidden when separated."""
        m = self.members[j]
        if self._last_search is None:
            self._last_search = CompiledSearch(m.bm)
            self._local = {int(node): v for v, node in enumerate(m.lattice)}
            self._forbid = np.zeros((self.K + 1, m.bm.n), dtype=np.bool_)
        forbid = None
        if self.sep and self.occupied:
            forbid = self._forbid
            forbid[:] = False
            for k, node in self.occupied:
                v = self._local.get(node)
                if v is not None:
                    forbid[k, v] = True

        def offer(total, walk):
            self.offer(self.paths[:j] + [walk], total)

        self._last_search.run(self, [(b, k0, v, h) for b, _, k0, v, h in children],
                              self.counts[m.idx].astype(np.int32), m.kept.w, value, offer, forbid=forbid)

    def _member_children(self, j: int, value: float) -> list:
        """Aircraft ``j``'s roots worth searching, ``(bound, position, k0, v, h)``, best bound first."""
        m = self.members[j]
        u, pr = self._weights()
        vals = m.plain_root_values(u)
        tail = self._tail(j, u, upto=j - 1, plain=True)          # aircraft j's root is not chosen yet
        lo = self._min_root(j, upto=j - 1)
        b = value + vals + tail
        b[:lo] = NEG
        if not (b > self._threshold()).any():
            return []                                # the plain bound prunes every root: no priced DP needed
        if pr is not None:
            lam, const = pr
            pvals, _, _ = m.root_values(lam[m.idx])
            b = np.minimum(b, value + pvals + const + self._tail(j, lam, upto=j - 1))
        if j == 0 and self.coverage_order:
            b = np.minimum(b, self.n * (value + vals))   # no aircraft covers more than aircraft 1 alone
        if self.sep and self.occupied:
            taken = np.zeros(b.size, dtype=bool)
            for k, node in self.occupied:
                taken |= (m.rk == k) & (m.root_lattice == node)
            b[taken] = NEG
        keep = np.flatnonzero(b > self._threshold())
        keep = keep[np.argsort(-b[keep], kind="stable")]
        return [(float(b[i]), int(i), *m.roots[i]) for i in keep]

    def _search_children(self, j: int, value: float, children: list, stale=None) -> None:
        """Search aircraft ``j``'s children ``(bound, root position or None, k, v, h)``, best first, each with
        its bound as the cap of its subtree; ``stale`` is the others' bound the children may reuse."""
        level = [c[0] for c in children]
        self.pending.append(level)
        try:
            for c, (b, i, k0, v, h) in enumerate(children):
                if b <= self._threshold():
                    break
                if self._expired():
                    raise SearchTimeout
                if i is not None:
                    self.root_pos[j] = i
                gain = self._add(j, k0, v) if k0 > 0 else 0.0
                self.paths[j].append((k0, v))
                self._node(j, value + gain, k0, v, h, stale, b)
                self.paths[j].pop()
                if k0 > 0:
                    self._remove(j, k0, v)
                level[c] = NEG
            level.clear()
        finally:
            if not level:
                self.pending.pop()

    def _node(self, j: int, value: float, k: int, v: int, h: int, stale, cap: float = np.inf) -> None:
        """A node; ``cap`` is its bound from the parent (no child's bound needs to exceed it)."""
        self.nodes += 1
        if k == self.K:
            self._start_member(j + 1, value, cap)
            return
        last = j == self.n - 1
        saved_lam, pre = None, None
        if not last and len(self.paths[j]) <= self.node_price_depth and self.node_price_iterations > 0:
            b, lam, pre = self._node_prices(j, value, k, v, h)
            if b <= self._threshold():
                return
            saved_lam, self.lam = self.lam, lam          # the subtree's prices
        try:
            self._expand(j, value, k, v, h, stale, pre, cap)
        finally:
            if saved_lam is not None:
                self.lam = saved_lam

    def _node_prices(self, j: int, value: float, k: int, v: int, h: int):
        """A few subgradient steps on the prices for this node's subtree (from the inherited ones).

        For any ``0 <= lam <= u`` the subtree's plans are worth at most ``value + sum(u - lam)`` plus
        aircraft ``j``'s longest path from its state and the others' from their roots, all priced with
        ``lam``; returns the smallest such bound found and its prices.  The DP walks are offered as plans.
        """
        m = self.members[j]
        u = self._uncovered()
        live = u > 0
        lam0 = np.minimum(self.lam, u)
        hs = h if m.fixed else 0

        def evaluate(lam):
            g = -(lam < u * (1 - 1e-12)).astype(np.float64)
            V, r, ov = m.bm.value_to_go(lam[m.idx], k + 1, overlaps=True)
            own = V[k][v, hs]
            # the DPs' own maximisers: their pairwise counts make the subgradient
            rest = m.bm.argmax_walk(V, r, ov, k, v, h) if own > NEG else None
            if rest is None:
                raise NoStep
            tail = float((u - lam).sum())
            g[m.idx] += m.bm.runs(rest)
            plan = [list(p) for p in self.paths[:j]] + [self.paths[j] + rest]
            for jj in range(j + 1, self.n):
                mm = self.members[jj]
                vals, Vt, rt, ovt = mm.root_values(lam[mm.idx], overlaps=True)
                lo = self._min_root(jj, upto=j)
                if lo >= vals.size or vals[lo:].max() == NEG:
                    raise NoStep
                i = lo + int(np.argmax(vals[lo:]))
                k0, v0, h0 = mm.roots[i]
                path = mm.bm.argmax_walk(Vt, rt, ovt, k0, v0, h0, [(k0, v0)] if k0 > 0 else [])
                tail += float(vals[i])
                g[mm.idx] += mm.bm.runs(path)
                plan.append(path)
            self._offer_if_feasible(plan)
            g[~live] = 0.0
            # the children's bounds come from this DP: value + r[k, v'] + V[k+1][v', h'] + tail
            return value + own + tail, g, (V, r, tail)

        best_b, best_lam, best_pre, no_plan = subgradient(
            lam0, u, evaluate, StepSize.rule(NODE_PRICE_RULE), self.node_price_iterations, 10 * self.eps,
            lambda: self.best_value, lambda _b, best: best <= self._threshold())
        return (NEG, lam0, None) if no_plan else (best_b, best_lam, best_pre)

    def _expand(self, j: int, value: float, k: int, v: int, h: int, stale, pre=None, cap: float = np.inf) -> None:
        """Bound the children of a node of aircraft ``j`` and search them, best bound first.

        ``pre = (V, r, tail)``: the node's priced DP and the others' priced bound (with the constant) from
        :meth:`_node_prices`; the children are bounded with them alone.  Otherwise the plain and the priced
        bound, the others' part reused from ``stale`` when that prunes.
        """
        m = self.members[j]
        last = j == self.n - 1
        moves = [(v2, h2) for v2, h2 in m.bm.moves(v, h)
                 if not (self.sep and (k + 1, int(m.lattice[v2])) in self.occupied)]
        hs = (lambda h2: h2) if m.fixed else (lambda h2: 0)
        children = []
        if pre is not None:
            Vl, rl, ptail = pre
            for v2, h2 in moves:
                o = Vl[k + 1][v2, hs(h2)]
                if o > NEG:
                    children.append((min(cap, value + rl[k, v2] + o + ptail), v2, h2))
            tails = (None, ptail)
        else:
            u, pr = self._weights()
            V, r = m.plain_value_to_go(u, k, v)
            own = [r[k, v2] + V[k + 1][v2, hs(h2)] for v2, h2 in moves]
            if last:
                tails = (0.0, None if pr is None else pr[1])
            else:
                thr = self._threshold()
                best_own = max(own, default=NEG)
                tails = stale
                known = [t for t in (tails or ()) if t is not None]
                if not known or value + best_own + min(known) > thr:
                    tails = self._bounds(j)
                    self.tail_recomputed += 1
            plain_tail, priced_tail = tails
            use_priced = pr is not None and priced_tail is not None and (not last or len(self.paths[j]) <= 3)
            if plain_tail is not None and value + max(own, default=NEG) + plain_tail <= self._threshold():
                use_priced = False                   # the plain bound prunes every child: no priced DP needed
            if use_priced:
                lam, const = pr
                Vl, rl = m.bm.value_to_go(lam[m.idx], k + 1)
            first = j == 0 and self.coverage_order
            for (v2, h2), o in zip(moves, own):
                if o == NEG:
                    continue
                b = value + o + plain_tail if plain_tail is not None else np.inf
                if first:
                    b = min(b, self.n * (value + o))      # no aircraft covers more than aircraft 1 alone
                if use_priced:
                    b = min(b, value + rl[k, v2] + Vl[k + 1][v2, hs(h2)] + priced_tail)
                children.append((min(cap, b), v2, h2))
        children.sort(reverse=True)
        self._search_children(j, value, [(b, None, k + 1, v2, h2) for b, v2, h2 in children],
                              tails if not last else None)
