"""Reproducers of solver bugs met by the conformance suite, and proof that the workaround holds."""

from __future__ import annotations

from pathlib import Path

import pytest

from cases import CASES
from uavsearch._highs import new_highs
from uavsearch.solvers import SolveOptions, Status, solve
from uavsearch.solvers.highs import PRESOLVE_ENUMERATION_OFF

DATA = Path(__file__).parent / "data"
OPTIMUM = 0.6304178341622702   # exhaustive enumeration of the case below


def _run_raw(**options):
    import highspy

    assert (DATA / "highs_enumeration_presolve_bug.mps").is_file(), "the reproducer file is missing"

    h = new_highs()
    h.setOptionValue("mip_rel_gap", 0.0)
    for k, v in options.items():
        h.setOptionValue(k, v)
    h.readModel(str(DATA / "highs_enumeration_presolve_bug.mps"))
    h.run()
    return h.getModelStatus(), h.getInfo().objective_function_value, highspy


@pytest.mark.slow                      # 3.7 s; the workaround's effect is in every HiGHS conformance case
def test_highs_enumeration_presolve_rule_reproducer():
    """HiGHS 1.16.0 with default presolve calls this feasible model infeasible.

    If this assertion on the default run starts failing, HiGHS has fixed the
    bug and the workaround in uavsearch/solvers/highs.py can be dropped.
    """
    status, _, highspy = _run_raw()
    import importlib.metadata

    if importlib.metadata.version("highspy") == "1.16.0":
        assert status == highspy.HighsModelStatus.kInfeasible
    off_status, off_obj, _ = _run_raw(presolve_rule_off=PRESOLVE_ENUMERATION_OFF)
    assert off_status == highspy.HighsModelStatus.kOptimal
    assert off_obj == pytest.approx(OPTIMUM, abs=1e-7)
    no_presolve, obj, _ = _run_raw(presolve="off")
    assert no_presolve == highspy.HighsModelStatus.kOptimal and obj == pytest.approx(OPTIMUM, abs=1e-7)


@pytest.mark.parametrize("backend", ["highs", "cvxpy"])
def test_backends_over_highs_survive_the_bug(backend):
    case = next(c for c in CASES if c.id == "fixed-wing-dense-l3-state-s2")
    r = solve(case.problem(), backend, options=SolveOptions(rel_gap=0.0))
    assert r.status == Status.OPTIMAL
    assert r.objective == pytest.approx(OPTIMUM, abs=1e-7)


def test_highs_thread_scheduler_is_reset_between_thread_counts():
    """HiGHS keeps one scheduler per process; a model asking for another thread count used to fail."""
    from uavsearch.models import build_spec
    from uavsearch.solvers.lp_bound import root_lp_bound

    problem = next(c for c in CASES if c.id == "fixed-wing-scattered-l4-free-s3").problem()
    ref = solve(problem, "enumerate").objective
    lp, _ = root_lp_bound(build_spec(problem, "flow"))
    assert lp >= ref - 1e-9
    for threads in (2, 1, 2):
        for backend in ("highs", "cvxpy"):
            r = solve(problem, backend, "paper-reduced", SolveOptions(threads=threads, rel_gap=0.0))
            assert r.status == Status.OPTIMAL, r.message
            assert r.objective == pytest.approx(ref, abs=1e-9)


def test_highs_survives_a_foreign_highs_run_in_the_process():
    """A CVXPY HiGHS solve with default options started the scheduler with another thread count; our next
    HiGHS run then failed with "Not Set" until every run resets the scheduler."""
    import subprocess
    import sys

    code = """
import cvxpy as cp
x = cp.Variable(3, boolean=True)
cp.Problem(cp.Maximize(cp.sum(x)), [cp.sum(x) <= 2]).solve(solver="HIGHS")
from uavsearch.scenario import scattered_instance
from uavsearch.problem import build_problem
from uavsearch.solvers import solve
r = solve(build_problem(scattered_instance(1), K=3), "highs")
print(r.status.value)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.stdout.strip().splitlines()[-1] == "optimal", out.stdout + out.stderr
