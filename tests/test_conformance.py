"""The conformance suite: every backend x every standard case equals exhaustive enumeration.

Like MOI.Test for JuMP: one set of cases (tests/cases.py) that every solver
wrapper must pass.  For each (backend, case) the result must be proved
optimal, equal the oracle's optimum, be a kinematically feasible walk, and
its coverage, recomputed from the scenario by the oracle's own geometry, must
equal the reported objective.
"""

from __future__ import annotations

import pytest

from cases import CASES
from conftest import MILP_BACKENDS, NATIVE_BACKENDS
from uavsearch.problem import PRINTED_14_TURNS
from uavsearch.problem import check_walk
from uavsearch.solvers import SolveOptions, Status, solve
from uavsearch.solvers.enumeration import _Geometry

TOL = 1e-7
EXACT = SolveOptions(rel_gap=0.0)


def recomputed_coverage(problem, walk) -> float:
    return _Geometry(problem).value(list(zip(walk.steps, walk.nodes)))


#: Formulations every backend must solve exactly (the printed paper is a different problem, below).
FORMULATIONS = ["paper-corrected", "paper-reduced", "flow", "flow-occupancy", "flow-fixed", "flow-fixed-elementary",
                "flow-fixed-bidirectional",
                "paper-fixed"]
#: One case per corner (platform x start) for the quick run of the other formulations.
CORNERS = [next(c for c in CASES if (c.kind, c.start) == corner)
           for corner in sorted({(c.kind, c.start) for c in CASES})]


def _tol(problem) -> float:
    """TOL relative to the map's mass: a map scaled by 1e-6 is checked as strictly as one of mass 1."""
    return TOL * float(problem.scenario.prior.sum())


def _check(problem, r, best, sized=True):
    tol = _tol(problem)
    assert r.status == Status.OPTIMAL, r.message
    assert r.objective == pytest.approx(best, abs=tol)
    assert check_walk(problem, r.walk) == []
    assert recomputed_coverage(problem, r.walk) == pytest.approx(r.objective, abs=1e-12 * problem.scenario.prior.sum())
    assert r.bound is not None and best - tol <= r.bound <= best + 10 * tol
    assert r.gap is not None and r.gap <= 1e-6
    if sized:
        assert r.size.variables > 0 and r.size.nonzeros > 0


#: The quick run, chosen so that each backend meets each formulation, each corner and each scale of the map at least once
#: without paying for the hardest MILPs twice (the whole product, every formulation x backend x case, runs with -m slow
#: in CI):
#: - paper-corrected (the default) on all six corners, less the fixed-wing free start, whose K = 6 model takes HiGHS,
#:   SCIP and CVXPY 6-10 s each here (CP-SAT keeps it, 1 s); flow-fixed covers that corner for them;
#: - flow-fixed on all six corners and on every scaled map; paper-corrected on the rotary-wing map of mass 1e-6;
#: - the other formulations on the fixed-wing start-state corner, where the turn rule binds and each solve is < 1.5 s.
#: - and none of the cells measured over 3 s here (warm, 2 workers): they run with the slow set.
SCALED = [c for c in CASES if "scaled" in c.id]
HARD_FOR_MILP = ("fixed-wing", "free")
SLOW_CELLS = {("scip", "paper-corrected", "rotary-wing", "free"), ("scip", "paper-corrected", "rotary-wing", "state"),
              ("scip", "paper-corrected", "fixed-wing", "state"), ("scip", "flow-fixed", "rotary-wing", "state"),
              ("cvxpy", "flow-fixed", "rotary-wing", "state")}


def _quick(backend, f, c) -> bool:
    if (backend, f, c.kind, c.start) in SLOW_CELLS and c not in SCALED:
        return False
    if c in SCALED:
        return f == "flow-fixed" or (f == "paper-corrected" and "scaled1e-06" in c.id
                                     and (c.kind == "rotary-wing" or backend == "cpsat"))
    if f == "flow-fixed":
        return c in CORNERS
    if f == "paper-corrected":
        return c in CORNERS and ((c.kind, c.start) != HARD_FOR_MILP or backend == "cpsat")
    return (c.kind, c.start) == ("fixed-wing", "state") and c in CORNERS


def _matrix():
    """(backend, formulation, case, marks): a quick selection, the rest marked slow."""
    return [pytest.param(b, f, c, id=f"{f}-{c.id}-{b}", marks=() if _quick(b, f, c) else pytest.mark.slow)
            for f in FORMULATIONS for c in CASES for b in MILP_BACKENDS]


def _cases(quick):
    return [pytest.param(c, id=c.id, marks=() if c in quick else pytest.mark.slow) for c in CASES]


@pytest.mark.parametrize("backend, formulation, case", _matrix())
def test_backend_equals_enumeration(backend, formulation, case, problems, oracle):
    problem = problems(case)
    best, _, count = oracle(case.id, problem)
    assert count > 0
    _check(problem, solve(problem, backend, formulation, EXACT), best)


@pytest.mark.parametrize("backend", NATIVE_BACKENDS)
@pytest.mark.parametrize("case", _cases(CASES))
def test_native_solver_equals_enumeration(backend, case, problems, oracle):
    problem = problems(case)
    best, _, _ = oracle(case.id, problem)
    _check(problem, solve(problem, backend, "paper-corrected", EXACT), best, sized=False)


@pytest.mark.parametrize("backend", [pytest.param(b, marks=pytest.mark.slow) if b in ("scip", "cvxpy", "highs") else b
                                     for b in MILP_BACKENDS + NATIVE_BACKENDS])   # quick: CP-SAT, the natives
@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=() if c in CORNERS[:1] else pytest.mark.slow)
                                  for c in CASES if c.kind == "fixed-wing"])
def test_printed_formulation_equals_enumeration_with_back_flight(backend, case, problems, oracle):
    """The printed (14) is a different problem: the turns -60/0/+60 and 180 degrees."""
    problem = problems(case)
    printed = problem.with_turns(PRINTED_14_TURNS)
    best, _, _ = oracle(case.id, printed)
    r = solve(problem, backend, "paper", EXACT)
    assert r.status == Status.OPTIMAL, r.message
    assert r.objective == pytest.approx(best, abs=_tol(problem))
    assert check_walk(printed, r.walk) == []


def test_every_backend_and_formulation_is_tested():
    from uavsearch.models import FORMULATIONS as ALL

    from uavsearch.solvers.registry import OPTIONAL

    # the optional backends (Gurobi) join when installed; the four of the brief are always there
    assert set(MILP_BACKENDS) - OPTIONAL == {"highs", "scip", "cpsat", "cvxpy"}
    assert set(NATIVE_BACKENDS) == {"bnb"}
    assert set(ALL) == set(FORMULATIONS) | {"paper"}


def test_cases_cover_every_corner():
    corners = {(c.kind, c.start) for c in CASES}
    assert corners == {(k, s) for k in ("fixed-wing", "rotary-wing") for s in ("free", "relocation", "state")}
