"""The team's set-packing master over the members' walks, priced exactly by bnb: each element counted once.

For a team, the bound of :mod:`.team` adds each member's pairwise-DP longest path under Lagrangian prices;
that is a relaxation twice over: a walk is paid again for mass it sees twice (multiplicity, issue 24) and
two members are paid for the same mass (overlap).  The master over *elementary* columns removes both::

    max  sum_e w_e y_e
    s.t. y_e - sum_{g, W} a_eW x_gW <= 0    (pi_e)      for every shared element e
         sum_W x_gW = n_g                    (sigma_g)   for every group g of n_g interchangeable aircraft
         0 <= y <= 1,  x >= 0

with ``a_eW`` = 1 when walk ``W`` sees ``e`` at least once (:class:`~.walk_lp.WalkMaster`).  For any prices
``0 <= pi <= w``::

    team optimum <= B(pi) = sum_e (w_e - pi_e) + sum_g n_g P_g(pi),   P_g(pi) >= max_W sum_e pi_e a_eW,

since ``w_e z_e <= (w_e - pi_e) + pi_e sum_m a_em`` for the team's coverage ``z_e = min(1, sum_m a_em)``.  The
pricing problem ``max_W sum_e pi_e a_eW`` is a single aircraft's search problem on the map ``pi``, so
``P_g`` is what bnb proves on it (:func:`~.search.search_problem`: its optimum, or its bound when stopped):
every iteration gives a valid bound, separation relaxed.  Column generation stops when the restricted
master's value meets the least ``B`` (Wentges' smoothing, as :func:`~.walk_lp.walk_lp_bound`).

The bound certifies a known plan (the sequential heuristic's after the coordinate ascent,
:func:`~uavsearch.solvers.team.ascent`), whose walks are the first columns.  Measured and not kept: the restricted
master solved as an integer program over its columns (HiGHS, at most one column through each (step, node) under
separation) found worse plans than the ascent (five aircraft, dense-0 K = 12: 0.8291 in 120 s over 780 columns,
against 0.8615), and fixing the master's heaviest column as one aircraft's walk gained 0.2 % (docs/solvers.md).
For one aircraft the master is exact (a mixture of walks is worth at most its best walk), so it is a team tool.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..defaults import MIN_SOLVER_SECONDS, TEAM_SMOOTHING
from .bounds import NEG
from .walk_lp import Generation, MasterResult, WalkMaster, generate

#: columns a pricing solve adds at most: its optimum and the incumbents it improved on, best first
COLUMNS_PER_PRICING = 4
#: bnb's options in pricing: no root prices (a pricing search explores a handful of nodes, and 100 subgradient
#: steps were most of its time: two aircraft, dense-0 K = 10, the master in 6.2 s instead of 9.8 s); no beam and no
#: greedy walk (the Python greedy from 16 roots was two thirds of the pricing time; the search's first dive and its
#: DP walks find the incumbent: the master converges to the same bound in 0.85 s instead of 2.4 s for two aircraft
#: at dense-0 K = 10, 2.1 instead of 3.8 s for three, 16.7 instead of 27.6 s for five at K = 12); no node fixing
#: and the operators built once per group (:meth:`_Group.bound`), which had been half of the pricing time; no state
#: fixing (a pricing search has no incumbent at its root, and explores a handful of nodes)
PRICING_OPTIONS = {"lagrangian_iterations": 0, "beam_width": 0, "greedy_starts": 0, "state_fixing": False}


@dataclass
class TeamLPResult(MasterResult):
    """The team's master (fields of :class:`~.walk_lp.MasterResult`, the bound on the team optimum, separation
    relaxed): ``value``/``paths``, the plan given (per member ``[(k, model index)]``; ``-inf``/``None`` without one),
    whose gap the bound certifies; ``pricing``: bnb's solves, their seconds and nodes, and how many stopped at their
    share of the limit; ``trace``: ``(seconds, lp, bound)`` per iteration."""

    paths: list | None
    pricing: dict
    trace: list = field(repr=False, default_factory=list)
    #: the last restricted master: its columns ``(group, elements seen, walk)``, their weights and the least bound's
    #: prices (what branch and price, :mod:`.team_bp`, starts its tree from)
    columns_found: list = field(repr=False, default_factory=list)
    x: np.ndarray = field(repr=False, default=None)
    prices: np.ndarray = field(repr=False, default=None)

    def record(self) -> dict:
        """The result as the ``team_lp`` record of a solve's JSON (docs/results-format.md)."""
        return {"bound": self.bound, "lp_value": self.lp_value, "converged": self.converged,
                "iterations": self.iterations, "columns": self.columns, "seconds": self.seconds,
                "plan_value": self.value, "gap": self.gap, "pricing": self.pricing}

    @property
    def gap(self) -> float:
        """``(bound - value) / value``, the certified relative gap of the best plan (inf without one)."""
        return (self.bound - self.value) / self.value if self.value > 0 else np.inf


def groups_of(team) -> list[list[int]]:
    """The members in groups of interchangeable aircraft (same platform, start and K), in member order."""
    from .team import interchangeable

    groups: list[list[int]] = []
    for j, m in enumerate(team.members):
        for g in groups:
            if interchangeable(team.members[g[0]], m):
                g.append(j)
                break
        else:
            groups.append([j])
    return groups


class _Group:
    """One group's pricing problem: its members' problem with the map replaced by the prices."""

    def __init__(self, team, members: list[int]) -> None:
        self.members = members
        self.rep = team.members[members[0]]
        self.idx = team.member_elements[members[0]]
        self.loc = [L.tocsc() for L in self.rep.elements.location]
        self._bound = None

    def bound(self, pi: np.ndarray):
        """The pricing problem's operators on the map ``pi`` (built once, re-weighted after)."""
        from .bounds import StateBound

        if self._bound is None:
            self._bound = StateBound(self.rep)
        return self._bound.with_weights(pi[self.idx])

    def priced(self, pi: np.ndarray, problem=None):
        """The group's problem (or ``problem``, one on the same elements) on the map ``pi`` (shared prices)."""
        from ..problem.elements import Elements

        p = self.rep if problem is None else problem
        e = p.elements
        return replace(p, elements=Elements(cells=e.cells, weights=np.ascontiguousarray(pi[self.idx]),
                                            location=e.location))

    def seen(self, walk) -> np.ndarray:
        """The shared elements walk ``[(k, lattice node)]`` sees at least once (its 0/1 column)."""
        cols = [self.loc[k - 1][:, self.rep.index_of(node)].indices for k, node in walk]
        return np.unique(self.idx[np.concatenate(cols)]) if cols else np.zeros(0, dtype=np.int64)


def price_walk(problem, bound, left: float | None, pricing_gap: float, stats: dict) -> tuple[float, list]:
    """One pricing solve: bnb on one aircraft's problem priced by the master (``bound``: its operators), within
    half of ``left`` seconds.  ``(proved bound, walks)``: ``-inf`` when it has no walk at all, ``inf`` when it
    stopped before proving any bound; the walks (``(k, lattice node)``) are its best and the runner-up incumbents it
    met on the way, best first (more columns per pricing).  ``stats`` counts the solves, seconds, nodes and stops."""
    from .search import search_problem

    share = None if left is None else max(left / 2, MIN_SOLVER_SECONDS)
    run = search_problem(problem, time_limit=share, rel_gap=pricing_gap, fix=False, bound=bound, **PRICING_OPTIONS)
    return pricing_outcome(run.problem, run.solver, run.finished, run.found, run.upper_bound,
                           run.build_seconds + run.solve_seconds, stats)


def pricing_outcome(problem, solver, finished: bool, found: bool, ub: float, seconds: float,
                    stats: dict) -> tuple[float, list]:
    """A pricing search's ``(proved bound, walks)`` as :func:`price_walk` returns them (``solver``: the search on
    ``problem``), counted in ``stats`` (solves, seconds, nodes, stops at the limit)."""
    stats["solves"] += 1
    stats["seconds"] += seconds
    stats["nodes"] += solver.nodes
    stats["at_limit"] += not finished
    if not found and finished:
        return -np.inf, []
    walks = [tuple((k, int(problem.nodes[v])) for k, v in path if k > 0)
             for _, path in solver.improvements[::-1][:COLUMNS_PER_PRICING]]
    return (ub if np.isfinite(ub) else np.inf), walks


def check_master_args(team, time_limit, rel_tol, smoothing, pricing_gap, plan):
    """The arguments the team's master and its branch and price (:mod:`.team_bp`) share, checked at the boundary:
    ``(time_limit, rel_tol, smoothing, pricing_gap, plan)``, or an ``InputError`` naming the field."""
    from .. import validate
    from ..defaults import MAX_TIME_LIMIT
    from ..problem.team import TeamProblem

    validate.instance("team", team, TeamProblem, "a TeamProblem (build_team, or team_of([problem]))")
    time_limit = validate.number("time_limit", time_limit, 0, MAX_TIME_LIMIT, lo_open=True, allow_none=True)
    rel_tol = validate.number("rel_tol", rel_tol, 0, 1, hi_open=True)
    smoothing = validate.number("smoothing", smoothing, 0, 1, hi_open=True)
    pricing_gap = validate.number("pricing_gap", pricing_gap, 0, 1, hi_open=True)
    if plan is not None:
        plan = validate.sequence("plan", plan, min_len=len(team.members), max_len=len(team.members))
        for j, (m, path) in enumerate(zip(team.members, plan)):
            for k, v in validate.sequence(f"plan[{j}]", path, min_len=0):
                validate.integer(f"plan[{j}].k", k, 0, team.K)
                validate.integer(f"plan[{j}].node", v, 0, m.n - 1)
    return time_limit, rel_tol, smoothing, pricing_gap, plan


def team_lp_bound(team, time_limit: float | None = None, rel_tol: float = 1e-6, smoothing: float = TEAM_SMOOTHING,
                  plan=None, pricing_gap: float = 0.0, max_iterations: int = 10_000) -> TeamLPResult:
    """Column generation on the team's master (module docstring), with bnb pricing each group exactly.

    ``plan``: the members' walks of a known plan (``[[(k, model index)], ...]`` per member, e.g. the sequential
    heuristic's after :func:`~uavsearch.solvers.team.ascent`): the first columns, and the plan whose gap the bound
    certifies.  ``time_limit`` bounds the whole run (the pricing solves get what is left).  ``pricing_gap``: bnb's
    relative gap in pricing (the bound stays valid; a positive gap trades tightness for speed).
    """
    from .. import validate

    time_limit, rel_tol, smoothing, pricing_gap, plan = check_master_args(team, time_limit, rel_tol, smoothing,
                                                                          pricing_gap, plan)
    max_iterations = validate.integer("max_iterations", max_iterations, 1, 10**7)
    t0 = time.perf_counter()
    w = np.asarray(team.weights, dtype=np.float64)
    groups = [_Group(team, g) for g in groups_of(team)]
    which = {j: gi for gi, g in enumerate(groups) for j in g.members}
    master = WalkMaster(w, [len(g.members) for g in groups])
    stats = {"solves": 0, "seconds": 0.0, "nodes": 0, "at_limit": 0}

    def left() -> float | None:
        return None if time_limit is None else time_limit - (time.perf_counter() - t0)

    def add(gi: int, walk, idx=None) -> bool:
        idx = groups[gi].seen(walk) if idx is None else idx
        return master.add(gi, tuple(walk), idx, np.ones(idx.size), list(walk))

    value = NEG
    if plan is not None:
        cover = np.zeros(team.num_elements, dtype=bool)
        for j, path in enumerate(plan):
            walk = [(k, int(team.members[j].nodes[v])) for k, v in path if k > 0]
            idx = groups[which[j]].seen(walk)
            cover[idx] = True
            add(which[j], walk, idx)
        value = float(w[cover].sum())

    def price(pi: np.ndarray) -> tuple[float, list]:
        """``(B(pi), [(group, walk)])`` with each group's best walk on the map ``pi``."""
        pi = np.minimum(np.maximum(pi, 0.0), w)
        total, new = float((w - pi).sum()), []
        for gi, g in enumerate(groups):
            ub, walks = price_walk(g.priced(pi), g.bound(pi), left(), pricing_gap, stats)
            if ub == -np.inf:
                return -np.inf, []                  # a group with no walk at all: no team plan
            total += len(g.members) * ub            # inf when stopped before any bound was proved
            new += [(gi, list(walk)) for walk in walks]
        return total, new

    best_bound = np.inf
    if master.size == 0:                            # no plan given: price the map itself for the first columns
        best_bound, first = price(w)
        for gi, walk in first:
            add(gi, walk)
    g = Generation(-np.inf, np.zeros(0), best_bound, w.copy(), False, 0, [])
    if {c[0] for c in master.columns} == set(range(len(groups))):     # a column for every group: the master is feasible
        g = generate(master, price, lambda col: add(*col), best_bound, w.copy(), rel_tol, smoothing, max_iterations,
                     lambda: time_limit is not None and left() <= 0, floor=value, t0=t0)
    best_bound, lp, converged, it, trace = g.bound, g.lp, g.converged, g.iterations, g.trace
    return TeamLPResult(bound=float(best_bound), lp_value=float(lp), converged=converged, iterations=it,
                        columns=master.size, seconds=time.perf_counter() - t0, value=value,
                        paths=None if plan is None else [list(p) for p in plan], pricing=stats, trace=trace,
                        columns_found=[(c[0], c[1], tuple(c[3])) for c in master.columns], x=g.x,
                        prices=np.minimum(g.prices, w))

__all__ = ["TeamLPResult", "groups_of", "team_lp_bound"]
