"""Bound-based state fixing (flow-fixed, paper-fixed): the bounds are bounds, the optimum survives."""

from __future__ import annotations

import numpy as np
import pytest

from cases import CASES
from uavsearch.errors import InputError
from uavsearch.models import build_spec
from uavsearch.problem import NO_HEADING, build_problem, walk_objective
from uavsearch.native.bounds import ThroughBounds
from uavsearch.scenario import dense_instance, scattered_instance
from uavsearch.solvers import SolveOptions, Status, solve
from uavsearch.native.search import greedy_walk

SMALL = [c for c in CASES if c.K <= 5][:6]


def _all_walks(problem):
    """Every feasible walk as a list of (k, node, state) by DFS over the walk structure's moves."""
    S = problem.structure
    K = problem.K
    alive = S.alive
    out = []

    def extend(path, k, v, h):
        if k == K:
            out.append(list(path))
            return
        for v2, h2 in S.moves(v, h):
            s2 = S.state(v2, h2 if S.fixed_wing else 0)
            if alive[k, s2]:
                path.append((k + 1, v2, s2))
                extend(path, k + 1, v2, h2 if S.fixed_wing else 0)
                path.pop()

    if problem.start_nodes is not None:
        v0, h0 = S.start
        extend([], 0, v0, h0 if S.fixed_wing else 0)
    else:
        first = NO_HEADING if S.fixed_wing else 0
        for k in range(1, (K - 1 if K >= 2 else 1) + 1):
            for v in range(problem.n):
                s = S.state(v, first)
                if alive[k - 1, s]:
                    extend([(k, v, s)], k, v, first)
    return out


def _coverage(problem, path):
    L = problem.elements.location
    seen = np.zeros(problem.elements.num_elements, dtype=bool)
    for k, v, _ in path:
        seen[L[k - 1][:, v].nonzero()[0]] = True
    return float(problem.elements.weights[seen].sum())


#: the start-state cases enumerate far more walks (11-15 s each), the rotary-wing free starts 4-5 s each: the slow
#: set runs them (the quick run keeps the two relocation starts)
_HEAVY = ("rotary-wing-dense-l4-state-s5", "rotary-wing-dense-l3-state-s6", "rotary-wing-dense-l4-free-s5",
          "rotary-wing-dense-l3-free-s6")


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=pytest.mark.slow if c.id in _HEAVY else ())
                                  for c in SMALL])
def test_through_bounds_bound_every_walk_through_every_pair(case, problems):
    problem = problems(case)
    tb = ThroughBounds(problem)
    best = np.full(tb.bound.reshape(problem.K, -1).shape, -np.inf)
    walks = _all_walks(problem)
    assert walks
    for path in walks:
        value = _coverage(problem, path)
        for k, _, s in path:
            best[k - 1, s] = max(best[k - 1, s], value)
    B = tb.bound.reshape(problem.K, -1)
    seen = np.isfinite(best)
    assert np.all(B[seen] >= best[seen] - 1e-12)
    assert tb.root_bound >= best.max() - 1e-12
    assert tb.walk_value <= best.max() + 1e-12          # the incumbent is a real walk's value
    keep = tb.keep(tb.walk_value)
    assert keep.reshape(problem.K, -1)[best >= best.max() - 1e-12].all()   # optimal walks survive


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=pytest.mark.slow if c.id in _HEAVY else ())
                                  for c in SMALL])
@pytest.mark.parametrize("share", [1.0, 0.9, 0.5])
@pytest.mark.parametrize("method", ["elementary", "bidirectional"])
def test_elementary_through_bounds_bound_every_better_walk(case, share, method, problems):
    """The element-memory DP's through-state bounds (ThroughBounds.tighten_elementary, and tighten_bidirectional:
    from both ends, joined at every step) are at least the best walk through each pair, for every pair that holds a
    walk worth more than the value fixed against, and below the pairwise ones; at the optimum, the optimal walks
    keep their pairs."""
    problem = problems(case)
    walks = _all_walks(problem)
    tb = ThroughBounds(problem)
    best = np.full(tb.bound.reshape(problem.K, -1).shape, -np.inf)
    for path in walks:
        value = _coverage(problem, path)
        for k, _, s in path:
            best[k - 1, s] = max(best[k - 1, s], value)
    opt = best.max()
    z = share * opt
    plain = tb.bound.copy()
    if method == "elementary":
        info = tb.tighten_elementary(z, labels=16, words=1, iterations=6)
    else:
        # bnb's root prices first (the formulation's order), then a capacity small enough to merge labels
        from uavsearch.native.search import BranchAndBound

        root = BranchAndBound(problem, bound=tb.bm)
        root.prepare()
        tb.use_search_root(root)
        plain = tb.bound.copy()
        info = tb.tighten_bidirectional(z, labels=4, words=1, iterations=6)
        # a better walk found by its DSSR is the value fixed against from then on: the bounds hold above it
        assert info["incumbent"] >= z and info["incumbent"] <= opt + 1e-12 * opt
        z = info["incumbent"]
    assert info and info["iterations"] >= 1
    B = tb.bound.reshape(problem.K, -1)
    better = best > z + 1e-12 * opt
    assert np.all(B[better] >= best[better] - 1e-12)
    assert np.all(tb.bound <= plain) and np.any(tb.bound < plain)      # these dense maps: it always cuts some
    assert tb.root_bound >= opt - 1e-12
    if share == 1.0:
        assert tb.keep(opt).reshape(problem.K, -1)[best >= opt - 1e-12].all()


@pytest.mark.parametrize("make, K", [(dense_instance, 8), (scattered_instance, 10)])
@pytest.mark.parametrize("seed", range(4))
def test_fixing_keeps_the_optimal_walk_on_paper_instances(make, K, seed):
    problem = build_problem(make(seed), K)
    opt = solve(problem, "bnb")
    assert opt.status == Status.OPTIMAL
    tb = ThroughBounds(problem)
    keep = tb.keep(tb.walk_value)
    S = problem.structure
    state = None
    for k, node in zip(opt.walk.steps, opt.walk.nodes):
        v = problem.index_of(node)
        if state is None:
            h = NO_HEADING
        else:
            h = next(j for j in range(6) if S.neighbours[state, j] == v)
        state = v
        assert keep[k - 1, v, h if S.fixed_wing else 0]
    assert tb.root_bound >= opt.objective - 1e-12
    assert tb.walk_value <= opt.objective + 1e-12


def test_fixed_formulation_solves_to_the_same_optimum_as_bnb():
    problem = build_problem(scattered_instance(3), 10)
    ref = solve(problem, "bnb")
    for form in ("flow-fixed", "paper-fixed"):
        r = solve(problem, "highs", form, SolveOptions(time_limit=60))
        assert r.status == Status.OPTIMAL
        assert r.objective == pytest.approx(ref.objective, abs=1e-9)
        spec = build_spec(problem, form)
        assert spec.families[-1].name == "objective_cutoff" and spec.families[-1].kind == "cut"
        assert spec.meta["fixing"]["pairs_kept"] < spec.meta["fixing"]["pairs_alive"]


def test_a_fixing_formulation_without_incumbent_says_so():
    problem = build_problem(scattered_instance(0), 4)
    with pytest.raises(InputError, match="incumbent"):
        build_spec(problem, "flow-fixed", incumbent=None)
    with pytest.raises(InputError, match="incumbent"):
        build_spec(problem, "paper-fixed", incumbent="best")


def test_a_given_incumbent_is_used_when_it_is_better():
    problem = build_problem(dense_instance(0), 8)
    opt = solve(problem, "bnb")
    spec = build_spec(problem, "flow-fixed", incumbent=(opt.walk, "bnb"))
    assert spec.meta["fixing"]["incumbent_source"] == "bnb"
    assert spec.meta["fixing"]["incumbent_value"] == pytest.approx(walk_objective(problem, opt.walk))
    auto = build_spec(problem, "flow-fixed")
    assert spec.size().variables <= auto.size().variables
    g = greedy_walk(problem)
    r = solve(problem, "highs", "flow-fixed", SolveOptions(time_limit=60), spec=spec)
    assert r.status == Status.OPTIMAL and r.objective == pytest.approx(opt.objective, abs=1e-9)
    assert r.objective >= walk_objective(problem, g) - 1e-12


def test_cpsat_relaxes_the_fractional_cutoff_soundly():
    from uavsearch.solvers.cpsat import integer_rows

    problem = build_problem(scattered_instance(3), 6)
    spec = build_spec(problem, "flow-fixed")
    A, lo, up = integer_rows(spec, np.ones(spec.num_vars))
    assert np.allclose(A.data, np.round(A.data))
    x = spec.encode(solve(problem, "bnb").walk)
    ax = A @ x
    assert np.all(ax >= lo - 1e-9) and np.all(ax <= up + 1e-9)       # the optimum stays feasible
    bad = spec.families[0]
    assert bad.kind == "model"


@pytest.mark.parametrize("case", [c for c in CASES if "scaled" not in c.id][::3], ids=lambda c: c.id)
def test_bnb_with_node_fixing_equals_enumeration(case, problems, oracle, monkeypatch):
    import uavsearch.native.search as bnb

    monkeypatch.setattr(bnb, "FIX_NODES_ABOVE", 0)          # fix on every size, not only large graphs
    problem = problems(case)
    best, _, _ = oracle(case.id, problem)
    r = solve(problem, "bnb")
    assert r.status == Status.OPTIMAL
    assert r.objective == pytest.approx(best, abs=1e-9 * problem.scenario.prior.sum())
    assert r.extra["nodes_kept"] <= problem.n


@pytest.mark.parametrize("seed", range(3))
def test_bnb_node_fixing_keeps_the_optimum_on_the_exact_graph(seed, monkeypatch):
    import uavsearch.native.search as bnb

    problem = build_problem(dense_instance(seed), 10)               # the grown (exact) graph: ~600 nodes
    fixed = solve(problem, "bnb")
    assert fixed.extra["nodes_kept"] < problem.n
    monkeypatch.setattr(bnb, "FIX_NODES_ABOVE", 10**9)
    plain = solve(problem, "bnb")
    assert fixed.objective == pytest.approx(plain.objective, abs=1e-12)
    assert fixed.walk.nodes == plain.walk.nodes or fixed.objective == pytest.approx(plain.objective, abs=1e-12)


@pytest.mark.parametrize("limit", [0.0, 1e-3])
def test_a_time_limited_bidirectional_fixing_stops_early_and_keeps_the_optimum(limit):
    """With no time to spare the element-memory DP stops after one DSSR round and skips the joins at every step;
    the pairs it keeps still hold the optimal walk, and the solve through it is still optimal."""
    from uavsearch.models.fixing import state_fixing

    problem = build_problem(dense_instance(1), 8)
    opt = solve(problem, "bnb")
    keep, info = state_fixing(problem, method="bidirectional", time_limit=limit)
    record = info["elementary"]
    assert record["iterations"] == 1 and record["joined_every_step"] is False
    S = problem.structure
    state = None
    for k, node in zip(opt.walk.steps, opt.walk.nodes):
        v = problem.index_of(node)
        h = NO_HEADING if state is None else next(j for j in range(6) if S.neighbours[state, j] == v)
        assert keep[k - 1, S.state(v, h)], (k, v)
        state = v
    r = solve(problem, "highs", "flow-fixed-bidirectional", SolveOptions(time_limit=30))
    assert r.status == Status.OPTIMAL and r.objective == pytest.approx(opt.objective, rel=1e-9)
    assert r.extra["fixing"]["elementary"]["joined_every_step"] is True      # 15 s of fixing is plenty at K = 8
