"""The beam search of bnb's first incumbent: a feasible walk, exactly valued, never above the optimum."""

import numpy as np
import pytest

from cases import CASES
from uavsearch.problem import check_walk, make_walk, walk_objective
from uavsearch.native import jit as _dp_kernels
from uavsearch.native.beam import beam_walk
from uavsearch.native.search import BranchAndBound

pytestmark = pytest.mark.skipif(not _dp_kernels.HAVE_NUMBA, reason="the beam search is compiled (numba)")


@pytest.mark.parametrize("width", [1, 7, 1000])
@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_the_beam_walk_is_feasible_and_no_better_than_the_optimum(case, width, problems, oracle):
    p = problems(case)
    best, _, _ = oracle(case.id, p)
    bb = BranchAndBound(p)
    V, r = bb.bm.value_to_go(bb.w, 0 if p.start_nodes is not None else 1)
    walk = beam_walk(bb, V, r, width)
    assert walk is not None and [k for k, _ in walk] == list(range(walk[0][0], p.K + 1))
    w = make_walk(p, [k for k, _ in walk], [v for _, v in walk])
    assert check_walk(p, w) == []
    value = walk_objective(p, w)
    assert value == pytest.approx(bb.path_value(walk), rel=1e-12)
    assert value <= best * (1 + 1e-12)


@pytest.mark.slow                      # 5 s; quick-suite budget: CI's slow set runs it
def test_a_wider_beam_finds_at_least_the_greedy_walk_on_long_horizons():
    """Dense-0 at K = 20 after node fixing: the beam's walk beats the greedy one (the reason it exists)."""
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance
    from uavsearch.native.search import fix_nodes

    p, _ = fix_nodes(build_problem(dense_instance(0), 20))
    bb = BranchAndBound(p)
    V, r = bb.bm.value_to_go(bb.w, 1)
    greedy = bb.path_value(bb.greedy())
    assert bb.path_value(beam_walk(bb, V, r)) > greedy
    assert np.isfinite(greedy)
