"""Honest results under limits: a time-limited incumbent is never called optimal."""

import pytest

from conftest import MILP_BACKENDS
from uavsearch.problem import build_problem, check_walk
from uavsearch.scenario import dense_instance
from uavsearch.solvers import SolveOptions, Status, solve


@pytest.fixture(scope="module")
def hard():
    return build_problem(dense_instance(1), K=10)


@pytest.mark.parametrize("backend", [pytest.param(b, marks=pytest.mark.slow) if b in ("scip", "cvxpy") else b
                                     for b in MILP_BACKENDS])      # quick: HiGHS and CP-SAT; 4-5 s each for the others
def test_time_limit_result_is_honest(hard, backend):
    r = solve(hard, backend, options=SolveOptions(time_limit=0.5))
    assert r.status in (Status.OPTIMAL, Status.FEASIBLE, Status.NO_SOLUTION)
    if r.status == Status.OPTIMAL:
        assert r.gap is not None and r.gap <= 1e-5
    if r.status == Status.FEASIBLE:
        assert r.walk is not None and check_walk(hard, r.walk) == []
        assert r.bound is None or r.bound >= r.objective - 1e-9
    assert r.status != Status.NO_SOLUTION  # anytime: a walk always comes back (greedy if nothing better)
    assert r.walk is not None and check_walk(hard, r.walk) == []
    assert r.solve_seconds < 30


def test_native_solver_under_a_time_limit_is_feasible_not_optimal():
    from uavsearch.scenario import dense_instance

    p = build_problem(dense_instance(2), K=18)
    r = solve(p, "bnb", options=SolveOptions(time_limit=0.3))
    assert r.status == Status.FEASIBLE and r.message == "time limit reached"
    assert r.walk is not None and check_walk(p, r.walk) == []
    assert r.bound > r.objective and r.gap > 0


def test_unknown_and_missing_solver_errors():
    from uavsearch.errors import InputError, SolverNotAvailable
    from uavsearch.solvers.base import Backend

    with pytest.raises(InputError, match="solver"):
        solve(None, "no-such-solver")

    class Missing(Backend):
        name, package, module = "missing", "not-a-real-package", "not_a_real_module_xyz"

    with pytest.raises(SolverNotAvailable, match="pip install not-a-real-package"):
        Missing.require()
    assert not Missing.available()


def test_enumeration_refuses_large_instances_up_front():
    """Refused by the walk-count estimate before enumerating (the message says 'up to'), not after 3M walks."""
    from uavsearch.errors import InputError
    from uavsearch.scenario import dense_instance
    from uavsearch.solvers.enumeration import MAX_WALKS, walk_count_bound

    p = build_problem(dense_instance(0), K=10)
    assert walk_count_bound(p) > 5 * MAX_WALKS
    with pytest.raises(InputError, match=r"up to .* walks .* use bnb"):
        solve(p, "enumerate")


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["sequential", "bnb"])
def test_a_team_solve_keeps_its_time_limit(solver):
    """The team's native backends stop at the limit (the sequential plan shares it among the aircraft, team bnb
    gives its first incumbent half and searches in what is left): two aircraft at dense K = 30, which neither
    finishes in minutes, come back with a checked plan within the limit and the package's 5 s margin."""
    import time

    from uavsearch.problem.team import build_team
    from uavsearch.scenario import Platform

    sc = dense_instance(0)
    team = build_team(sc, [Platform(), Platform()], 30)
    t0 = time.perf_counter()
    r = solve(team, solver, options=SolveOptions(time_limit=4.0))
    wall = time.perf_counter() - t0
    assert r.walks is not None and team.check(r.walks) == [] and r.status == Status.FEASIBLE
    assert wall < 4.0 + 5.0, wall
    if solver == "sequential":
        assert r.extra["members_at_limit"] >= 1 and "share of the time limit" in r.message


def test_a_team_backend_that_cannot_stop_refuses_a_time_limit():
    from uavsearch.errors import InputError
    from uavsearch.problem.team import build_team
    from uavsearch.scenario import Platform, scattered_instance

    team = build_team(scattered_instance(3), [Platform(), Platform()], 2)
    with pytest.raises(InputError, match="time_limit"):
        solve(team, "enumerate", options=SolveOptions(time_limit=5.0))
    assert solve(team, "enumerate").status == Status.OPTIMAL


def test_a_solver_stopped_from_outside_keeps_the_incumbent_it_streamed(monkeypatch):
    """With a limit, HiGHS runs in a child that streams its incumbents and bounds (solvers/child.py). A child
    stuck past the limit (here: one that reports an incumbent and a bound, then hangs, as HiGHS in presolve would)
    is stopped from outside at the limit plus the grace, and the result is that incumbent, marked the solver's and
    time-limited, with the bound it reported, and says it was stopped from outside."""
    import time

    from uavsearch.native.parallel import can_fork
    from uavsearch.native.search import greedy_walk
    from uavsearch.scenario import scattered_instance
    from uavsearch.solvers import child, highs
    from uavsearch.solvers.result import Primal, Termination

    if not can_fork():
        pytest.skip("no fork here")
    p = build_problem(scattered_instance(3), K=4)
    walk = greedy_walk(p)

    def stuck(spec, options, report=None):
        report("incumbent", spec.encode(walk).astype(float), 0.9)       # in the solver's (scaled) units
        report("bound", None)
        time.sleep(60)

    monkeypatch.setattr(highs, "_solve_here", stuck)
    monkeypatch.setattr(child, "grace", lambda limit: 1.0)
    t0 = time.perf_counter()
    r = solve(p, "highs", "flow", SolveOptions(time_limit=0.5))
    assert time.perf_counter() - t0 < 10
    assert r.status == Status.FEASIBLE and r.termination == Termination.TIME_LIMIT and r.primal == Primal.INCUMBENT
    assert r.walk == walk and r.extra["stopped_from_outside"] and "stopped from outside" in r.message
    assert r.bound == pytest.approx(0.9 / r.extra.get("objective_scale", 1.0)) and r.bound >= r.objective


def test_a_refusal_inside_the_child_reaches_the_caller_as_itself():
    from uavsearch.errors import InputError
    from uavsearch.scenario import scattered_instance

    p = build_problem(scattered_instance(3), K=3)
    with pytest.raises(InputError, match="^solver_option=.*HiGHS does not accept"):
        solve(p, "highs", "flow", SolveOptions(time_limit=5, solver_options={"presolve": "maybe"}))
