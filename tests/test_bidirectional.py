"""uavsearch.native.bidirectional: the element-memory DP from both ends is a bound on every case, never above the
pairwise DP, the optimum itself with every element remembered, and its joins bound every walk through a state."""

import numpy as np
import pytest
from cases import CASES

from uavsearch.native import bidirectional
from uavsearch.native.bidirectional import BidirectionalBound
from uavsearch.native.bounds import StateBound, ThroughBounds
from uavsearch.native.elementary import ElementaryBound, root_states

TOL = 1e-12


def _pairwise_bound(p, bm, prices):
    eb = ElementaryBound(bm, labels=8, words=1)
    return eb.dssr(bm.w, prices, root_states(p, bm), iterations=1).bound       # empty memory: the pairwise DP


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=() if i % 3 == 0 else pytest.mark.slow)
                                  for i, c in enumerate(CASES) if c.K >= 2])
def test_bidirectional_dp_is_a_bound_below_the_pairwise_dp(case, problems, oracle):
    p = problems(case)
    opt = oracle(case.id, p)[0]
    scale = max(float(p.elements.weights.sum()), 1e-300)
    bm = StateBound(p)
    rng = np.random.default_rng(3)
    for prices in (bm.w, bm.w * rng.uniform(0.2, 1.0, bm.E)):
        pairwise = _pairwise_bound(p, bm, prices)
        for labels, words in ((2, 1), (8, 1), (64, 2)):          # small capacities merge labels: looser, a bound
            for k_mid in {1, p.K // 2, p.K - 1}:
                for lb in (None, 0.9 * opt, opt):
                    res = BidirectionalBound(bm, p, labels, words, k_mid=k_mid).dssr(bm.w, prices, iterations=6,
                                                                                     lb=lb)
                    assert res.bound >= opt - TOL * scale, (labels, words, k_mid, lb)
                    assert res.bound <= max(pairwise, lb or -np.inf) + TOL * scale, (labels, words, k_mid, lb)
                    assert res.walk is None or res.walk_value <= res.bound + TOL * scale


@pytest.mark.parametrize("case", [c for c in CASES if c.K >= 2 and ("scaled" in c.id or c.id.endswith(("-s1", "-s5")))],
                         ids=lambda c: c.id)
def test_full_memory_without_merges_is_the_optimum(case, full_memory):
    p, opt, bm, words = full_memory(case)
    # DSSR off: one round from the whole memory (the ``memory`` DSSR starts from)
    res = BidirectionalBound(bm, p, labels=4096, words=words).dssr(bm.w, bm.w, iterations=1, memory=np.arange(bm.E))
    assert res.merges == (0, 0) and res.iterations == 1
    assert np.array_equal(res.memory, np.arange(bm.E))
    assert res.bound == pytest.approx(opt, rel=1e-9, abs=1e-15)


def test_dssr_from_a_given_memory_stays_a_bound(problems, oracle):
    """DSSR started from the heaviest elements (or run for one round on them: DSSR off) is still a bound, never above
    the pairwise DP; a memory larger than the labels hold is refused."""
    case = next(c for c in CASES if c.id.startswith("fixed-wing-dense") and "free" in c.id)
    p = problems(case)
    opt = oracle(case.id, p)[0]
    bm = StateBound(p)
    scale = max(float(bm.w.sum()), 1e-300)
    pairwise = _pairwise_bound(p, bm, bm.w)
    heaviest = np.argsort(-bm.w, kind="stable")[:64]
    for iterations in (1, 6):
        res = BidirectionalBound(bm, p, 16, 1).dssr(bm.w, bm.w, iterations=iterations, memory=heaviest)
        assert opt - TOL * scale <= res.bound <= pairwise + TOL * scale
        assert set(heaviest.tolist()) <= set(res.memory.tolist())
    with pytest.raises(ValueError, match="capacity"):
        BidirectionalBound(bm, p, 16, 1).dssr(bm.w, bm.w, memory=np.arange(65))


def test_the_plain_python_kernels_give_the_compiled_labels():
    """One function, two speeds: numba's compiled forward DP and joins and the same functions run as Python agree."""
    case = next(c for c in CASES if c.id.startswith("fixed-wing-scattered-l3-free"))
    p = case.problem()
    bm = StateBound(p)
    compiled = BidirectionalBound(bm, p, labels=4, words=1).dssr(bm.w, bm.w, iterations=3, lb=0.0)
    from uavsearch.native import jit

    with jit.plain_python():
        assert not hasattr(bidirectional.kernels()[0], "py_func")
        python = BidirectionalBound(bm, p, labels=4, words=1).dssr(bm.w, bm.w, iterations=3, lb=0.0)
    assert python.bound == pytest.approx(compiled.bound, rel=1e-12)
    assert np.array_equal(python.memory, compiled.memory)


def test_the_middle_step_is_checked():
    case = next(c for c in CASES if c.K >= 3)
    p = case.problem()
    bm = StateBound(p)
    for bad in (0, p.K):
        with pytest.raises(ValueError, match="k_mid"):
            BidirectionalBound(bm, p, 4, 1, k_mid=bad)
    with pytest.raises(ValueError, match="full=True"):
        BidirectionalBound(bm, p, 4, 1).through_all(bm.w, bm.w, np.zeros(0, dtype=np.int64), 0.0)
    with pytest.raises(MemoryError):
        BidirectionalBound(bm, p, labels=10**7, words=16)


def test_the_fixing_takes_bnb_root_prices_without_raising_a_bound(problems):
    """ThroughBounds.use_search_root: every pair's bound only falls, and the incumbent is bnb's when better."""
    from uavsearch.native.search import BranchAndBound

    case = next(c for c in CASES if c.id.startswith("fixed-wing-dense") and "free" in c.id)
    p = problems(case)
    tb = ThroughBounds(p, iterations=0)
    before, walk = tb.bound.copy(), tb.walk_value
    root = BranchAndBound(p, bound=tb.bm)
    root.prepare()
    value = tb.use_search_root(root)
    assert np.all(tb.bound <= before)
    assert value == tb.walk_value >= max(walk, root.best_value) - 1e-15
