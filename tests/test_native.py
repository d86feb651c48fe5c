"""The native solver's bound: compiled and numpy passes agree, and every bound is a bound."""

import numpy as np
import pytest

from cases import CASES
from uavsearch.problem import FIXED_WING_TURNS
from uavsearch.problem import _dp_kernels
from uavsearch.solvers.bnb import BranchAndBound
from uavsearch.problem.bounds import StateBound

PICK = [c for c in CASES if c.id.endswith(("free-s1", "state-s2", "reloc-s5", "free-s7", "state-s8"))]


@pytest.mark.skipif(not _dp_kernels.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("case", PICK, ids=lambda c: c.id)
def test_compiled_and_numpy_dp_agree(case, problems):
    p = problems(case)
    rng = np.random.default_rng(0)
    u = p.elements.weights * (rng.random(p.elements.num_elements) < 0.7)
    k_from = 0 if p.start_nodes is not None else 1
    Vc, rc = StateBound(p, compiled=True).value_to_go(u, k_from)
    Vn, rn = StateBound(p, compiled=False).value_to_go(u, k_from)
    assert np.allclose(rc, rn)
    for k in range(max(k_from - 1, 0), p.K + 1):
        a, b = np.asarray(Vc[k]), np.asarray(Vn[k])
        assert np.array_equal(np.isinf(a), np.isinf(b))
        assert np.allclose(a[np.isfinite(a)], b[np.isfinite(b)])


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_root_bounds_are_upper_bounds(case, problems, oracle):
    p = problems(case)
    best, _, _ = oracle(case.id, p, FIXED_WING_TURNS)
    plain = BranchAndBound(p, lagrangian_iterations=0)
    plain.solve()
    priced = BranchAndBound(p, lagrangian_iterations=40)
    priced.solve()
    assert plain.root_bound >= best - 1e-12
    assert priced.root_bound >= best - 1e-12
    assert priced.root_bound <= plain.root_bound + 1e-12
    no_overlap = BranchAndBound(p, pairwise=False, lagrangian_iterations=0)
    no_overlap.solve()
    assert no_overlap.root_bound >= plain.root_bound - 1e-12   # the pairwise bound is the tighter one
    assert no_overlap.best_value == pytest.approx(best, abs=1e-12)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_node_prices_keep_the_optimum(case, problems, oracle):
    """Subgradient prices re-split at every node (all depths): the same optimum as enumeration on every case."""
    p = problems(case)
    best, _, _ = oracle(case.id, p, FIXED_WING_TURNS)
    s = BranchAndBound(p, node_price_depth=p.K, node_price_iterations=4)
    finished, bound = s.solve()
    assert finished and s.best_value == pytest.approx(best, rel=1e-9, abs=1e-15)
