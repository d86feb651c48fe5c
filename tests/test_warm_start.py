"""Warm starts: every MILP backend takes a walk as MIP start and still proves the same optimum."""

import pytest

from cases import CASES
from conftest import MILP_BACKENDS
from uavsearch.models import build_spec
from uavsearch.solvers import SolveOptions, Status, get_backend, solve
from uavsearch.native.search import greedy_walk

CASE = next(c for c in CASES if c.id == "fixed-wing-dense-l4-free-s1")


@pytest.fixture(scope="module")
def problem():
    return CASE.problem()


def test_greedy_walk_is_feasible_and_not_better_than_the_optimum(problem):
    from uavsearch.problem import check_walk, walk_objective

    walk = greedy_walk(problem)
    assert check_walk(problem, walk) == []
    assert walk_objective(problem, walk) <= solve(problem, "bnb").objective + 1e-12


@pytest.mark.parametrize("formulation", [pytest.param("paper-corrected", marks=pytest.mark.slow), "flow"])
@pytest.mark.parametrize("backend", [pytest.param(b, marks=pytest.mark.slow) if b in ("scip", "cvxpy") else b
                                     for b in MILP_BACKENDS])          # quick: HiGHS and CP-SAT; all in the slow set
def test_mip_start_is_accepted_and_the_optimum_unchanged(problem, backend, formulation):
    opt = solve(problem, "bnb").objective
    start = solve(problem, "bnb").walk          # the optimum itself as start
    spec = build_spec(problem, formulation)
    assert spec.violation(spec.encode(start)) == 0
    r = solve(problem, backend, formulation, SolveOptions(rel_gap=0.0, warm_start=start))
    assert r.status == Status.OPTIMAL
    assert r.objective == pytest.approx(opt, abs=1e-9)
    if "warm_start" in get_backend(backend).supports:
        assert r.warm_start_used is True
    else:
        assert r.warm_start_used is None
