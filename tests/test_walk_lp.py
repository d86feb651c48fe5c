"""The LP over walks (column generation): it equals the master LP over every walk, and it is a bound."""

import highspy
import numpy as np
import pytest

from cases import CASES
from uavsearch._highs import new_highs
from uavsearch.native.bounds import StateBound
from uavsearch.solvers.enumeration import _enumerate
from uavsearch.native.walk_lp import walk_lp_bound

PICK = [c for c in CASES if c.id.endswith(("free-s1", "state-s2", "reloc-s5", "free-s7", "state-s8", "scaled1e-06-s22"))]


def full_master(p) -> float:
    """The master LP with a column for every feasible walk (dominated starts included), by HiGHS."""
    bm = StateBound(p)
    pos = {int(v): i for i, v in enumerate(p.nodes)}
    cols = [bm.runs([(k, pos[v]) for k, v in walk]) for walk in _enumerate(p)]
    A = np.array(cols).T                                        # E x walks
    E, N = A.shape
    h = new_highs()
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = E + N, E + 1
    scale = float(bm.w.sum())                                 # HiGHS's tolerances are absolute
    lp.col_cost_ = np.concatenate([-bm.w / scale, np.zeros(N)])
    lp.col_lower_ = np.zeros(E + N)
    lp.col_upper_ = np.concatenate([np.ones(E), np.full(N, inf)])
    lp.row_lower_ = np.concatenate([np.full(E, -inf), [1.0]])
    lp.row_upper_ = np.concatenate([np.zeros(E), [1.0]])
    M = np.zeros((E + 1, E + N))
    M[:E, :E] = np.eye(E)
    M[:E, E:] = -A
    M[E, E:] = 1.0
    import scipy.sparse as sp

    C = sp.csc_matrix(M)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = C.indptr, C.indices, C.data
    h.passModel(lp)
    h.run()
    assert h.getModelStatus() == highspy.HighsModelStatus.kOptimal
    return -h.getInfo().objective_function_value * scale


@pytest.mark.parametrize("case", PICK, ids=lambda c: c.id)
def test_column_generation_solves_the_master_over_all_walks(case, problems, oracle):
    p = problems(case)
    best, _, _ = oracle(case.id, p)
    r = walk_lp_bound(p)
    assert r.converged
    exact = full_master(p)
    scale = float(p.elements.weights.sum())
    assert r.bound == pytest.approx(exact, rel=1e-6, abs=1e-9 * scale)
    assert r.lp_value <= r.bound + 1e-12 * scale
    # a bound, no higher than where it started (bnb's subgradient prices), and its walk is a real one
    assert best - 1e-12 * scale <= r.bound <= r.subgradient_bound + 1e-12 * scale
    assert r.value == pytest.approx(StateBound(p).path_value(r.walk), rel=1e-12)
    assert r.value <= best + 1e-12 * scale
    # the mixture is the master's optimum: weights summing to 1, crediting each element its runs, capped at 1
    bm = StateBound(p)
    assert sum(a for a, _ in r.mixture) == pytest.approx(1.0, abs=1e-7)
    credit = sum(a * bm.runs(walk) for a, walk in r.mixture)
    assert float(bm.w @ np.minimum(credit, 1.0)) == pytest.approx(r.lp_value, rel=1e-6, abs=1e-9 * scale)


def test_a_stopped_column_generation_still_gives_a_bound():
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance
    from uavsearch.solvers import solve

    p = build_problem(dense_instance(0), 10)
    opt = solve(p, "bnb").objective
    r = walk_lp_bound(p, max_iterations=2)
    assert not r.converged and r.iterations == 2
    assert r.lp_value < r.bound and r.bound >= opt - 1e-12
    full = walk_lp_bound(p)
    assert full.converged and opt - 1e-12 <= full.bound <= r.bound
    # the trace: one (seconds, master, best bound) per iteration; the best bound never rises, the master never falls
    assert len(full.trace) == full.iterations and full.columns >= len(full.mixture) >= 1
    bounds, masters = [b for _, _, b in full.trace], [m for _, m, _ in full.trace]
    assert all(b2 <= b1 for b1, b2 in zip(bounds, bounds[1:]))
    assert all(m2 >= m1 - 1e-12 for m1, m2 in zip(masters, masters[1:]))


# quick: the maps of small mass (where a root LP once came out under the optimum); the rest run with the slow set
QUICK = {c.id for c in CASES if "scaled" in c.id}


@pytest.mark.parametrize("case", [pytest.param(c, marks=() if c.id in QUICK else pytest.mark.slow) for c in CASES],
                         ids=lambda c: c.id)
def test_the_lp_over_walks_is_the_flow_formulations_lp(case, problems, oracle):
    """Dantzig-Wolfe: the walk polytope is the flow polytope's integer hull and the flow polytope is integral,
    so the LP relaxation of ``flow`` is the LP over walks.  Two independent computations of one number (and,
    on the maps of mass 1e-3 and 1e-6, of a root LP that once came out under the integer optimum)."""
    from uavsearch.models import build_spec
    from uavsearch.solvers.lp_bound import root_lp_bound

    p = problems(case)
    best, _, _ = oracle(case.id, p)
    flow, _ = root_lp_bound(build_spec(p, "flow"))
    scale = float(p.elements.weights.sum())
    walk = walk_lp_bound(p)
    assert walk.converged and walk.bound == pytest.approx(flow, rel=1e-7, abs=1e-12 * scale)
    assert flow >= best - 1e-12 * scale            # so the LP over walks is a bound on every case
    for form in ("paper-corrected", "flow-fixed"):
        lp, _ = root_lp_bound(build_spec(p, form))
        assert lp is not None and lp >= best * (1 - 1e-9), form
