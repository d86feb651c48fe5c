"""Rank-1 cuts on element triples for the team's set-packing master, priced exactly (issue 24, item 3).

The master of :mod:`.team_lp` covers an element at weight one with a mixture of walks no integer plan has: three
walks seeing ``{e1, e2}``, ``{e2, e3}`` and ``{e1, e3}`` at 1/2 each cover the triple with 1.5 aircraft.  Half of the
coverage rows ``y_e - sum_W a_eW x_W <= 0`` and half of the bounds ``y_e <= 1`` of a triple ``T``, summed and rounded
down (``y`` and ``x`` are integers in a plan), give the rank-1 Chvatal-Gomory cut (Jepsen, Petersen, Spoorendonk and
Pisinger 2008 cut set-*partitioning* rows this way; these are the master's own *covering* rows)::

    sum_{e in T} y_e <= 1 + sum_W ceil(|W & T| / 2) x_W                                     (sigma_T >= 0)

which the mixture above violates by 1/2.  With the cuts' duals the Lagrangian bound of the master becomes, for any
prices ``pi >= 0`` and ``sigma >= 0``::

    B(pi, sigma) = sum_e max(0, w_e - pi_e - sum_{T ∋ e} sigma_T) + sum_T sigma_T + sum_g n_g P_g(pi, sigma),
    P_g(pi, sigma) >= max_W  f(W),   f(W) = sum_{e in W} pi_e + sum_T sigma_T ceil(|W & T| / 2),

valid because every plan meets every cut and covers each element at most once.  The pricing objective ``f`` is no
longer a weighted coverage: a walk earns ``sigma_T`` for the first element of ``T`` it sees, nothing for the
second, ``sigma_T`` again for the third.  :class:`CutPricing` is bnb's search on it, exact: a node's value is ``f`` of
its prefix (per triple, the count of its elements the prefix has seen), and its bound the pairwise DP on the
uncovered elements weighted by what each can still add at most: ``pi_e`` plus, per triple, ``sigma_T`` when the
prefix has seen none or two of ``T``, ``sigma_T / 2`` when it has seen one (the other two then add ``sigma_T``
together, or nothing).  It is bnb's Python search (the compiled one knows weighted coverage only), so it is used
only when some cut has a positive dual; without one the pricing is :func:`~.team_lp.price_walk`'s compiled search.

:func:`team_cut_bound` converges the master without cuts (:func:`~.team_lp.team_lp_bound`), then in each round
separates the most violated triples among the heaviest covered elements from the restricted master's optimum, adds
them, and converges again with the cut-aware pricing.  Every pricing's ``B`` is a bound, so the least one met is a
bound at any stop.  Measured in docs/solvers.md ("Rank-1 cuts on element triples").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..defaults import CUT_CANDIDATES, CUT_PER_ELEMENT, CUT_PER_ROUND, CUT_ROUNDS, MIN_SOLVER_SECONDS, TEAM_SMOOTHING
from .bounds import StateBound
from .search import BranchAndBound
from .team_lp import PRICING_OPTIONS, TeamLPResult, _Group, check_master_args, groups_of, price_walk, pricing_outcome, \
    team_lp_bound
from .walk_lp import WalkMaster, generate


def cut_value(seen: np.ndarray, cuts: np.ndarray) -> np.ndarray:
    """``ceil(|W & T| / 2)`` for each cut ``T`` (rows of ``cuts``, element ids) of a walk that sees ``seen``."""
    if not len(cuts):
        return np.zeros(0, dtype=np.int64)
    hit = np.isin(cuts, seen).sum(axis=1)
    return (hit + 1) // 2


class CutMaster(WalkMaster):
    """The team's restricted master (:class:`~.walk_lp.WalkMaster`, 0/1 coverage) with rank-1 triple cuts as rows
    ``sum_{e in T} y_e - sum_W ceil(|W & T| / 2) x_W <= 1``; its duals are ``[pi; sigma]``."""

    def __init__(self, w: np.ndarray, sizes) -> None:
        super().__init__(w, sizes)
        self.cuts = np.zeros((0, 3), dtype=np.int64)
        self.cut_rows: list[int] = []
        self._y = np.zeros(self.E)
        self._incidence = None

    def _extra_rows(self, group: int, idx: np.ndarray, coef: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = cut_value(idx, self.cuts)
        on = np.flatnonzero(c)
        return np.asarray(self.cut_rows, dtype=np.int64)[on], -c[on].astype(np.float64)

    def add_cut(self, triple) -> None:
        """Add the cut of ``triple`` (three element ids, each credited by some column already)."""
        T = np.asarray(sorted(int(e) for e in triple), dtype=np.int64)
        if T.size != 3 or np.unique(T).size != 3 or (self.y_col[T] < 0).any():
            raise ValueError(f"a cut needs three distinct credited elements, not {T.tolist()}")
        cols, vals = [int(c) for c in self.y_col[T]], [1.0, 1.0, 1.0]
        for xc, (_, idx, _, _) in zip(self.x_col, self.columns):
            c = int(cut_value(idx, T[None, :])[0])
            if c:
                cols.append(xc)
                vals.append(-float(c))
        row = self.h.getNumRow()
        self.h.addRow(-self._inf, 1.0, len(cols), np.asarray(cols, dtype=np.int32), np.asarray(vals))
        self.cuts = np.vstack([self.cuts, T[None, :]])
        self.cut_rows.append(row)

    def solve(self):
        value, pi, x = super().solve()
        sol = self.h.getSolution()
        # a <= row of a minimisation has a dual <= 0: sigma = -dual, in the map's units
        sigma = np.maximum(-np.asarray(sol.row_dual)[np.asarray(self.cut_rows, dtype=np.int64)], 0.0) * self.scale
        col = np.asarray(sol.col_value)
        self._y = np.where(self.y_col >= 0, col[np.maximum(self.y_col, 0)], 0.0)
        return value, np.concatenate([pi, sigma]), x

    def incidence(self) -> sp.csr_matrix:
        """Elements x cuts, 1 where the element is in the cut's triple (built again only when cuts were added)."""
        if self._incidence is None or self._incidence.shape[1] != len(self.cuts):
            r = np.repeat(np.arange(len(self.cuts)), 3)
            self._incidence = sp.csr_matrix((np.ones(r.size), (self.cuts.ravel(), r)), shape=(self.E, len(self.cuts)))
        return self._incidence

    def y(self) -> np.ndarray:
        """The last optimum's ``y`` (0 for the elements no column credits)."""
        return self._y

    def clip(self, prices: np.ndarray) -> np.ndarray:
        return np.concatenate([np.minimum(prices[:self.E], self.w), np.maximum(prices[self.E:], 0.0)])


def separate(master: CutMaster, x: np.ndarray, candidates: int = CUT_CANDIDATES, per_round: int = CUT_PER_ROUND,
             per_element: int = CUT_PER_ELEMENT, tol: float = 1e-4) -> list[tuple[int, int, int]]:
    """The most violated triple cuts at the master's last optimum ``(y, x)``: triples of its ``candidates``
    heaviest covered elements (``w_e y_e``), violation above ``tol``, at most ``per_round`` of them and each element
    in at most ``per_element``, none already in."""
    y, w = master.y(), master.w
    cand = np.flatnonzero(y > 1e-6)
    cand = cand[np.argsort(-(w[cand] * y[cand]), kind="stable")][:candidates]
    support = np.flatnonzero(x > 1e-9)
    if cand.size < 3 or not support.size:
        return []
    pos = np.full(master.E, -1, dtype=np.int64)
    pos[cand] = np.arange(cand.size)
    a = np.zeros((support.size, cand.size), dtype=np.int64)       # a[s, i]: support column s sees candidate i
    for s, j in enumerate(support):
        p = pos[master.columns[j][1]]
        a[s, p[p >= 0]] = 1
    xs = x[support]
    yc = y[cand]
    have = {tuple(int(e) for e in T) for T in master.cuts}
    found = []
    for i in range(cand.size - 2):
        for j in range(i + 1, cand.size - 1):
            count = (a[:, i] + a[:, j])[:, None] + a[:, j + 1:]
            viol = yc[i] + yc[j] + yc[j + 1:] - 1.0 - xs @ ((count + 1) // 2)
            for t in np.flatnonzero(viol > tol):
                T = tuple(sorted((int(cand[i]), int(cand[j]), int(cand[j + 1 + t]))))
                if T not in have:
                    found.append((float(viol[t]), T))
    found.sort(key=lambda f: (-f[0], f[1]))
    use, per = [], {}
    for _, T in found:
        if all(per.get(e, 0) < per_element for e in T):
            use.append(T)
            for e in T:
                per[e] = per.get(e, 0) + 1
            if len(use) >= per_round:
                break
    return use


class CutPricing(BranchAndBound):
    """bnb's search on the pricing objective under triple cuts (module docstring): ``f(W) = sum_{e in W} pi_e +
    sum_T sigma_T ceil(|W & T| / 2)``, exact.  ``M``: the cuts' incidence (elements x cuts, this problem's element
    numbering), ``sigma``: their duals.  The Python search (``compiled=False``), without root prices, beam, greedy
    walk or state fixing, as every pricing solve."""

    def __init__(self, problem, pi: np.ndarray, M: sp.csr_matrix, sigma: np.ndarray, time_limit=None,
                 rel_gap: float = 0.0, bound=None) -> None:
        self.pi = np.ascontiguousarray(pi, dtype=np.float64)
        self.M = M.tocsr()
        self.sigma = np.ascontiguousarray(sigma, dtype=np.float64)
        self.tc = np.zeros(self.sigma.size, dtype=np.int64)        # per cut: the elements of it the prefix has seen
        upper = self.pi + self.M @ self.sigma                       # the most an element can add
        bound = StateBound(problem).with_weights(upper) if bound is None else bound.with_weights(upper)
        super().__init__(problem, time_limit=time_limit, rel_gap=rel_gap, compiled=False, bound=bound,
                         **PRICING_OPTIONS)

    def _move(self, ids: np.ndarray, step: int) -> float:
        """Move the triples' counts by ``step`` (+1 or -1) for each element of ``ids`` (all newly seen, or all newly
        unseen); the change in ``f``'s cut part."""
        if not ids.size or not self.sigma.size:
            return 0.0
        c, a = np.unique(self.M[ids].indices, return_counts=True)
        before = self.tc[c]
        self.tc[c] = before + step * a
        return float(self.sigma[c] @ ((self.tc[c] + 1) // 2 - (before + 1) // 2))

    def _add(self, k: int, v: int) -> float:
        idx = self.bm.seen(k, v)
        new = idx[self.counts[idx] == 0]
        self.counts[idx] += 1
        return float(self.pi[new].sum()) + self._move(new, 1)

    def _remove(self, k: int, v: int) -> None:
        idx = self.bm.seen(k, v)
        self.counts[idx] -= 1
        self._move(idx[self.counts[idx] == 0], -1)

    def _uncovered(self) -> np.ndarray:
        # per triple, what one more element of it can add at most: sigma with none or two seen, sigma / 2 with one
        # (the other two add sigma together, or nothing), nothing with all three
        share = np.select([self.tc == 1, self.tc >= 3], [0.5, 0.0], 1.0) * self.sigma
        return np.where(self.counts == 0, self.pi + self.M @ share, 0.0)

    def path_value(self, path) -> float:
        cells = np.unique(np.concatenate([self.bm.seen(k, v) for k, v in path])) if path else np.zeros(0, np.int64)
        value = float(self.pi[cells].sum())
        if self.sigma.size and cells.size:
            c, a = np.unique(self.M[cells].indices, return_counts=True)
            value += float(self.sigma[c] @ ((a + 1) // 2))
        return value


def _local_cuts(cuts: np.ndarray, idx: np.ndarray, E: int) -> sp.csr_matrix:
    """The cuts' incidence in a member's numbering (``idx``: its element -> the shared one)."""
    inv = np.full(E, -1, dtype=np.int64)
    inv[idx] = np.arange(idx.size)
    loc = inv[cuts] if len(cuts) else np.zeros((0, 3), dtype=np.int64)
    r, c = np.nonzero(loc >= 0)
    return sp.csr_matrix((np.ones(r.size), (loc[r, c], r)), shape=(idx.size, len(cuts)))


def price_under_cuts(g: _Group, pi: np.ndarray, cuts: np.ndarray, sigma: np.ndarray, left: float | None,
                     pricing_gap: float, stats: dict) -> tuple[float, list]:
    """One group's pricing solve under the cuts (``sigma``: their duals; all zero: the compiled pricing of
    :func:`~.team_lp.price_walk`): ``(proved bound on max_W f(W), walks)`` as ``price_walk``."""
    E = pi.size
    on = np.flatnonzero(sigma > 0)
    if not on.size:
        return price_walk(g.priced(pi), g.bound(pi), left, pricing_gap, stats)
    M = _local_cuts(cuts[on], g.idx, E)
    pi_l, sig = pi[g.idx], sigma[on]
    upper = pi_l + M @ sig
    shared = np.zeros(E)
    shared[g.idx] = upper                    # the map of the most each element can add: the search's weights
    problem = g.priced(shared)
    share = None if left is None else max(left / 2, MIN_SOLVER_SECONDS)
    t0 = time.perf_counter()
    bb = CutPricing(problem, pi_l, M, sig, time_limit=share, rel_gap=pricing_gap, bound=g.bound(shared))
    finished, pending = bb.solve(1)
    found = bool(bb.best_path)
    stats["cut_solves"] = stats.get("cut_solves", 0) + 1
    return pricing_outcome(problem, bb, finished, found, bb.proved_bound(finished, found, pending),
                           time.perf_counter() - t0, stats)


@dataclass
class TeamCutResult(TeamLPResult):
    """The master with rank-1 triple cuts (:class:`~.team_lp.TeamLPResult`'s fields, ``bound`` the least met with or
    without cuts); ``without_cuts``: the bound before the first cut; ``rounds``: per round ``{cuts, lp before, lp
    after pricing, bound, iterations, seconds}``; ``cuts``: the triples (element ids)."""

    without_cuts: float = np.inf
    rounds: list = field(default_factory=list)
    cuts: list = field(default_factory=list)

    def record(self) -> dict:
        return {**super().record(), "without_cuts": self.without_cuts, "cut_rounds": self.rounds,
                "cuts": len(self.cuts)}


def team_cut_bound(team, plan=None, rounds: int = CUT_ROUNDS, time_limit: float | None = None, rel_tol: float = 1e-6,
                   smoothing: float = TEAM_SMOOTHING, pricing_gap: float = 0.0,
                   max_iterations: int = 10_000) -> TeamCutResult:
    """The team master's bound tightened by ``rounds`` rounds of rank-1 triple cuts (module docstring), from the
    master without cuts (:func:`~.team_lp.team_lp_bound`, ``plan`` its first columns).  ``time_limit`` bounds the
    whole run; the bound is the least met, valid at any stop."""
    from .. import validate

    time_limit, rel_tol, smoothing, pricing_gap, plan = check_master_args(team, time_limit, rel_tol, smoothing,
                                                                          pricing_gap, plan)
    rounds = validate.integer("rounds", rounds, 0, 10_000)
    t0 = time.perf_counter()
    base = team_lp_bound(team, time_limit, rel_tol, smoothing, plan, pricing_gap, max_iterations)
    w = np.asarray(team.weights, dtype=np.float64)
    E = w.size
    groups = [_Group(team, g) for g in groups_of(team)]
    stats = dict(base.pricing)
    master = CutMaster(w, [len(g.members) for g in groups])

    def left() -> float | None:
        return None if time_limit is None else time_limit - (time.perf_counter() - t0)

    def add(col) -> bool:
        gi, walk = col
        idx = groups[gi].seen(walk)
        return master.add(gi, tuple(walk), idx, np.ones(idx.size), list(walk))

    for gi, _, walk in base.columns_found:
        add((gi, list(walk)))

    def price(at: np.ndarray) -> tuple[float, list]:
        at = master.clip(at)
        pi, sigma = at[:E], at[E:]
        total = float(np.maximum(w - pi - master.incidence() @ sigma, 0.0).sum() + sigma.sum())
        new = []
        for gi, g in enumerate(groups):
            ub, walks = price_under_cuts(g, pi, master.cuts, sigma, left(), pricing_gap, stats)
            if ub == -np.inf:
                return -np.inf, []
            total += len(g.members) * ub
            new += [(gi, list(walk)) for walk in walks]
        return total, new

    bound, prices, record, it = base.bound, base.prices, [], base.iterations
    lp, x, converged, trace = base.lp_value, base.x, base.converged, list(base.trace)
    if master.size and base.converged:
        lp, _, x = master.solve()
    for _ in range(rounds):
        if not base.converged or (time_limit is not None and left() <= 0) or bound - base.value <= rel_tol * bound:
            break
        cuts = separate(master, x)
        if not cuts:
            break
        t1 = time.perf_counter()
        for T in cuts:
            master.add_cut(T)
        lp_cut, _, _ = master.solve()
        start = np.concatenate([prices, np.zeros(E + len(master.cuts) - prices.size)])
        g = generate(master, price, add, bound, start, rel_tol, smoothing, max_iterations,
                     lambda: time_limit is not None and left() <= 0, floor=base.value, t0=t0)
        bound, prices, lp, x, converged = g.bound, g.prices, g.lp, g.x, g.converged
        it += g.iterations
        trace += g.trace
        record.append({"cuts": len(cuts), "lp_with_cuts": lp_cut, "lp": lp, "bound": bound,
                       "iterations": g.iterations, "seconds": time.perf_counter() - t1, "converged": converged})
    return TeamCutResult(bound=float(bound), lp_value=float(lp), converged=converged, iterations=it,
                         columns=master.size, seconds=time.perf_counter() - t0, value=base.value, paths=base.paths,
                         pricing=stats, trace=trace, columns_found=[(c[0], c[1], tuple(c[3])) for c in master.columns],
                         x=x, prices=prices, without_cuts=base.bound, rounds=record,
                         cuts=[tuple(int(e) for e in T) for T in master.cuts])


__all__ = ["CutMaster", "CutPricing", "TeamCutResult", "cut_value", "separate", "team_cut_bound"]
