"""The native solver's bound: compiled and numpy passes agree, and every bound is a bound."""

import numpy as np
import pytest

from cases import CASES
from uavsearch.native import jit as _dp_kernels
from uavsearch.native.search import BranchAndBound
from uavsearch.native.bounds import StateBound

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


@pytest.mark.skipif(not _dp_kernels.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("case", PICK, ids=lambda c: c.id)
def test_compiled_and_numpy_dp_agree_with_states_fixed(case, problems):
    """Random (step, state) pairs killed, whole nodes at some steps among them (which the compiled DP skips, leaving
    its buffer's -inf): the compiled and the numpy DP still agree, and every value is at most the unfixed one."""
    p = problems(case)
    rng = np.random.default_rng(1)
    u = p.elements.weights * (rng.random(p.elements.num_elements) < 0.8)
    k_from = 0 if p.start_nodes is not None else 1
    full = StateBound(p, compiled=True)
    keep = rng.random(full.alive.shape) < 0.7
    keep[:, rng.random(full.n) < 0.3, :] = False                        # whole nodes dead at every step
    c, n = full.with_states(keep), StateBound(p, compiled=False).with_states(keep)
    died = c.kill_states(rng.random(c.alive.shape) < 0.1)
    n.kill_states(~c.alive)
    assert died.shape == (p.K, p.n) and not (died & c.alive.any(axis=2)).any()
    (Vc, _), (Vn, _), (Vf, _) = c.value_to_go(u, k_from), n.value_to_go(u, k_from), full.value_to_go(u, k_from)
    for k in range(max(k_from - 1, 0), p.K + 1):
        a, b, f = np.asarray(Vc[k]), np.asarray(Vn[k]), np.asarray(Vf[k])
        assert np.array_equal(np.isinf(a), np.isinf(b))
        assert np.allclose(a[np.isfinite(a)], b[np.isfinite(b)])
        assert np.all(a <= f + 1e-12)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_root_bounds_are_upper_bounds(case, problems, oracle):
    p = problems(case)
    best, _, _ = oracle(case.id, p)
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
    best, _, _ = oracle(case.id, p)
    s = BranchAndBound(p, node_price_depth=p.K, node_price_iterations=4)
    finished, bound = s.solve()
    assert finished and s.best_value == pytest.approx(best, rel=1e-9, abs=1e-15)


def _states_of(p, walk):
    """``(k, model node, heading slot)`` of every waypoint of an enumerated walk ``[(k, lattice id)]``."""
    from uavsearch.problem.kinematics import NO_HEADING

    prev = p.start_nodes[1] if p.start_nodes is not None else None
    out = []
    for k, node in walk:
        i = p.index_of(node)
        h = 0 if not p.fixed_wing else (NO_HEADING if prev is None else p.structure.step_heading(prev, i))
        out.append((k, i, h))
        prev = i
    return out


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_state_fixing_keeps_the_optimal_walk(case, problems, oracle):
    """State fixing after the root work, and again against every better walk found, kills only the (step, state)
    pairs no walk better than the incumbent passes through: at the end every state of an enumerated optimal walk
    still lives, the optimum is enumeration's, and the problem's own aliveness is untouched."""
    p = problems(case)
    best, walk, _ = oracle(case.id, p)
    before = p.structure.alive.copy()
    s = BranchAndBound(p)
    finished, bound = s.solve()
    assert finished and s.best_value == pytest.approx(best, rel=1e-9, abs=1e-15)
    assert bound >= best - 1e-12 * max(float(p.elements.weights.sum()), 1e-300)
    assert s.state_fixing_result is not None and s.state_fixing_result["states_kept"] >= len(walk)
    for k, v, h in _states_of(p, walk):
        assert s.bm.alive[k - 1, v, h], (k, v, h)
    assert np.array_equal(p.structure.alive, before)


def _search(p, **kw):
    s = BranchAndBound(p, **kw)
    finished, bound = s.solve()
    return s, finished, bound


@pytest.mark.skipif(not _dp_kernels.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_compiled_search_is_the_python_search(case, problems, oracle):
    """The compiled depth-first search visits the same nodes as the Python one and ends with the same optimum
    (every case: fixed and rotary wing, free start, relocation, start state, scaled maps), with and without the
    pairwise overlap and the prices, the prices at every depth too (their rewards kept element by element or
    multiplied out at each node), and with fitted price bands (:mod:`uavsearch.native.bands`)."""
    p = problems(case)
    best, _, _ = oracle(case.id, p)
    for kw in ({}, {"pairwise": False}, {"lagrangian_iterations": 0, "dp_incumbent": False},
               {"price_depth": p.K}, {"price_depth": p.K, "kept_prices": False}, {"state_fixing": False},
               {"price_bands": True}, {"price_bands": True, "kept_prices": False}):
        c, fc, _ = _search(p, compiled=True, **kw)
        py, fp, _ = _search(p, compiled=False, **kw)
        assert fc and fp
        assert c.nodes == py.nodes, kw
        assert c.best_value == pytest.approx(best, rel=1e-9, abs=1e-15)
        assert py.best_value == pytest.approx(best, rel=1e-9, abs=1e-15)
        assert c.path_value(c.best_path) == pytest.approx(c.best_value, rel=1e-12, abs=1e-15)


@pytest.mark.skipif(not _dp_kernels.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("seed,K", [(0, 12), pytest.param(1, 14, marks=pytest.mark.slow), (3, 13)])
def test_compiled_search_beyond_enumeration(seed, K):
    """Dense maps past enumeration's reach: the compiled and the Python search prove the same optimum in the same
    number of nodes (the kept rewards and overlaps, plain and priced, updated element by element, do not drift),
    with the prices to depth 3, at every depth, and in fitted price bands."""
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance

    p = build_problem(dense_instance(seed), K)
    for kw in ({}, {"price_depth": K}, {"price_bands": True}):
        c, fc, _ = _search(p, compiled=True, **kw)
        py, fp, _ = _search(p, compiled=False, **kw)
        assert fc and fp and c.nodes == py.nodes, kw
        assert c.best_value == pytest.approx(py.best_value, rel=1e-12)
        # state fixing against the incumbent, and again against the better walks found (the same pairs both ways)
        fix_c, fix_py = c.state_fixing_result, py.state_fixing_result
        assert fix_c == {**fix_py, "seconds": fix_c["seconds"]}
        assert fix_c["states_kept"] < fix_c["states_alive"]


@pytest.mark.skipif(not _dp_kernels.HAVE_NUMBA, reason="numba not installed")
def test_compiled_search_time_limit_is_honest():
    """Stopped by the clock, the compiled search returns its incumbent as feasible with a bound between the
    incumbent and the root bound, and a second run to the end proves a value inside that interval."""
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance
    from uavsearch.solvers import SolveOptions, solve

    p = build_problem(dense_instance(0), 16)
    r = solve(p, "bnb", options=SolveOptions(time_limit=0.05))
    full = solve(p, "bnb")
    assert full.status.value == "optimal"
    if r.status.value == "optimal":           # a very fast machine: then it must be the optimum
        assert r.objective == pytest.approx(full.objective)
        return
    assert r.status.value == "feasible" and r.termination.value == "time_limit"
    assert r.objective <= full.objective + 1e-12
    assert full.objective <= r.bound + 1e-12 <= r.extra["root_bound"] + 2e-12


def test_the_price_depth_is_one_rule_and_an_option():
    """By default the search prices the first PRICE_DEPTH_MIN steps and every step with more than
    PRICE_STEPS_TO_GO steps to go; ``--solver-option price_depth=N`` sets it, checked at the boundary, and every
    depth proves the same optimum."""
    from uavsearch.defaults import PRICE_DEPTH_MIN, PRICE_STEPS_TO_GO
    from uavsearch.errors import InputError
    from uavsearch.native.search import default_price_depth
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance
    from uavsearch.solvers import SolveOptions, solve

    assert default_price_depth(PRICE_STEPS_TO_GO) == PRICE_DEPTH_MIN
    assert default_price_depth(PRICE_STEPS_TO_GO + PRICE_DEPTH_MIN + 5) == PRICE_DEPTH_MIN + 5
    p = build_problem(dense_instance(2), 10)
    assert BranchAndBound(p).price_depth == default_price_depth(10)
    ref = solve(p, "bnb")
    nodes = set()
    for depth in (0, 1, 6, 10):
        r = solve(p, "bnb", options=SolveOptions(solver_options={"price_depth": depth}))
        assert r.status.value == "optimal" and r.objective == pytest.approx(ref.objective, rel=1e-12)
        nodes.add(r.nodes)
    assert len(nodes) > 1                       # the option reaches the search
    for bad in (-1, 10**6, "x"):
        with pytest.raises(InputError, match="price_depth"):
            solve(p, "bnb", options=SolveOptions(solver_options={"price_depth": bad}))


def test_state_fixing_is_a_solver_option():
    """``--solver-option state_fixing=false`` switches the search's state fixing off: the same optimum, no record of
    it in the result; a value that is not a boolean is refused naming the option."""
    from uavsearch.errors import InputError
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance
    from uavsearch.solvers import SolveOptions, solve

    p = build_problem(dense_instance(0), 10, dilated=False)
    on = solve(p, "bnb")
    off = solve(p, "bnb", options=SolveOptions(solver_options={"state_fixing": "false"}))
    assert on.status.value == off.status.value == "optimal"
    assert on.objective == pytest.approx(off.objective, rel=1e-12)
    fixing = on.extra["state_fixing"]
    assert 0 < fixing["states_kept"] < fixing["states_alive"] and "state_fixing" not in off.extra
    with pytest.raises(InputError, match="state_fixing"):
        solve(p, "bnb", options=SolveOptions(solver_options={"state_fixing": "maybe"}))
