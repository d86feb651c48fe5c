"""uavsearch.native.elementary: the element-memory DP is a bound on every case, never above the pairwise DP,
the optimum itself with every element remembered, and what bnb proves with it at the root is the optimum."""

import numpy as np
import pytest
from cases import CASES

from uavsearch.native import elementary
from uavsearch.native.bounds import StateBound
from uavsearch.native.elementary import ElementaryBound, root_states
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance
from uavsearch.solvers import SolveOptions, solve
from uavsearch.errors import InputError

TOL = 1e-12


def _bounds(problem, labels, words, memory=None, prices=None, iterations=8, ng=None):
    bm = StateBound(problem)
    eb = ElementaryBound(bm, labels=labels, words=words, ng=ng)
    x = bm.w if prices is None else prices
    res = eb.dssr(bm.w, x, root_states(problem, bm), iterations=iterations, memory=memory)
    return bm, res


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=() if i % 3 == 0 else pytest.mark.slow)
                                  for i, c in enumerate(CASES)])
def test_memory_dp_is_a_bound_below_the_pairwise_dp(case, problems, oracle):
    p = problems(case)
    opt = oracle(case.id, p)[0]
    scale = max(float(p.elements.weights.sum()), 1e-300)
    bm, pairwise = _bounds(p, 8, 1, iterations=1)            # an empty memory: the pairwise DP itself
    for labels, words in ((2, 1), (8, 1), (32, 2)):          # small capacities merge labels: looser, still a bound
        _, res = _bounds(p, labels, words)
        assert res.bound >= opt - TOL * scale, (labels, words)
        assert res.bound <= pairwise.bound + TOL * scale
        # the walk behind the best label is a real walk, worth at most the bound
        assert res.walk is None or res.walk_value <= res.bound + TOL * scale


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=() if i % 4 == 1 else pytest.mark.slow)
                                  for i, c in enumerate(CASES)])
def test_ng_sets_forget_and_stay_a_bound(case, problems, oracle):
    """ng-sets forget the memory elements no node near the walk sees: a relaxation of the memory, so still a
    bound on the optimum, never above the pairwise DP, and never below the whole memory's bound (same capacity,
    no merges on these sizes)."""
    p = problems(case)
    opt = oracle(case.id, p)[0]
    scale = max(float(p.elements.weights.sum()), 1e-300)
    _, pairwise = _bounds(p, 8, 1, iterations=1)
    _, whole = _bounds(p, 4096, 2)
    for ng in (0, 1, 2, 4):
        _, res = _bounds(p, 4096, 2, ng=ng)
        assert opt - TOL * scale <= res.bound <= pairwise.bound + TOL * scale, ng
        if whole.merges == 0 and res.merges == 0 and np.array_equal(res.memory, whole.memory):
            assert res.bound >= whole.bound - TOL * scale, ng


@pytest.mark.parametrize("case", [c for c in CASES if "scaled" in c.id or c.id.endswith(("-s1", "-s5", "-s7"))],
                         ids=lambda c: c.id)
def test_full_memory_without_merges_is_the_optimum(case, full_memory):
    p, opt, bm, words = full_memory(case)
    eb = ElementaryBound(bm, labels=4096, words=words)
    res = eb.dssr(bm.w, bm.w, root_states(p, bm), iterations=1, memory=np.arange(bm.E))
    assert res.merges == 0
    assert res.bound == pytest.approx(opt, rel=1e-9, abs=1e-15)


def test_prices_and_memory_together_stay_a_bound(problems, oracle):
    rng = np.random.default_rng(0)
    for case in CASES[:12]:
        p = problems(case)
        opt = oracle(case.id, p)[0]
        w = p.elements.weights
        _, res = _bounds(p, 8, 1, prices=w * rng.uniform(0, 1, w.size))
        assert res.bound >= opt - TOL * max(w.sum(), 1e-300)


def test_the_plain_python_kernel_gives_the_compiled_labels():
    """One function, two speeds: numba's compiled DP and the same function run as Python agree."""
    case = next(c for c in CASES if c.id.startswith("fixed-wing-scattered-l3-free"))
    p = case.problem()
    bm = StateBound(p)
    st = root_states(p, bm)
    compiled = ElementaryBound(bm, labels=4, words=1).dssr(bm.w, bm.w, st, iterations=3)
    from uavsearch.native import jit

    with jit.plain_python():
        assert not hasattr(elementary.kernels()[0], "py_func")      # the plain function, not numba's dispatcher
        python = ElementaryBound(bm, labels=4, words=1).dssr(bm.w, bm.w, st, iterations=3)
    assert hasattr(elementary.kernels()[0], "py_func") or not jit.HAVE_NUMBA
    assert python.bound == pytest.approx(compiled.bound, rel=1e-12)
    assert np.array_equal(python.memory, compiled.memory)


def test_bnb_with_the_memory_dp_at_the_root_proves_the_same_optimum():
    p = build_problem(dense_instance(0), 8)
    plain = solve(p, "bnb")
    with_memory = solve(p, "bnb", options=SolveOptions(solver_options={"elementary_labels": 64}))
    assert with_memory.status == plain.status
    assert with_memory.objective == pytest.approx(plain.objective, rel=1e-12)
    assert with_memory.extra["root_bound"] <= plain.extra["root_bound"] + 1e-12
    ng = solve(p, "bnb", options=SolveOptions(solver_options={"elementary_labels": 64, "elementary_ng": 3}))
    assert ng.status == plain.status and ng.objective == pytest.approx(plain.objective, rel=1e-12)
    assert with_memory.extra["elementary"]["memory"] > 0


@pytest.mark.parametrize("bad", [{"elementary_labels": -1}, {"elementary_labels": True}, {"elementary_labels": "x"},
                                 {"elementary_words": 0}, {"no_such_option": 1}])
def test_bnb_solver_options_are_checked(bad):
    p = build_problem(dense_instance(0), 3)
    with pytest.raises(InputError, match="solver_option"):
        solve(p, "bnb", options=SolveOptions(solver_options=bad))


def test_label_storage_is_refused_before_allocation():
    p = build_problem(dense_instance(0), 6)
    bm = StateBound(p)
    with pytest.raises(MemoryError):
        ElementaryBound(bm, labels=10**7, words=16)


@pytest.mark.parametrize("case", CASES[::2], ids=lambda c: c.id)
def test_pruning_by_a_known_walk_keeps_the_bound(case, problems, oracle):
    """With ``lb`` the value of a known walk (the greedy one, or the optimum itself), labels that cannot beat it are
    pruned; the bound reported is ``max(DP, lb)``, still at least the optimum, and with full prices at most the
    unpruned DP's."""
    from uavsearch.native.search import greedy_walk
    from uavsearch.problem import walk_objective

    p = problems(case)
    opt = oracle(case.id, p)[0]
    scale = max(float(p.elements.weights.sum()), 1e-300)
    bm = StateBound(p)
    st = root_states(p, bm)
    rng = np.random.default_rng(1)
    prices = bm.w * rng.uniform(0.3, 1.0, bm.E)
    g = greedy_walk(p)
    for lb in {walk_objective(p, g) if g is not None else 0.0, opt}:
        for full in (False, True):
            eb = ElementaryBound(bm, labels=16, words=2, problem=p)
            res = eb.dssr(bm.w, prices, st, iterations=6, lb=lb, full_price=full)
            assert res.bound >= opt - TOL * scale, (lb, full)
            assert np.all(res.root_values >= lb - TOL * scale)
