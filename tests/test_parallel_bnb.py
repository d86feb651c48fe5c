"""The native branch and bound on two processes: the same optimum as one process and as enumeration."""

from __future__ import annotations

import pytest
from cases import CASES

from uavsearch.cli import main
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance
from uavsearch.solvers import SolveOptions, solve
from uavsearch.native.parallel import can_fork

pytestmark = pytest.mark.skipif(not can_fork(), reason="the parallel search forks")

PICK = [c for c in CASES if c.id.endswith(("free-s1", "state-s2", "reloc-s5", "free-s7", "state-s8", "free-s3"))]


@pytest.mark.parametrize("case", PICK, ids=lambda c: c.id)
def test_two_workers_equal_enumeration(case, problems, oracle):

    p = problems(case)
    best, _, _ = oracle(case.id, p)
    r = solve(p, "bnb", options=SolveOptions(threads=2))
    assert r.status.value == "optimal" and r.objective == pytest.approx(best, rel=1e-9, abs=1e-15)
    assert r.extra["workers"] == 2


def test_two_workers_equal_one_on_a_long_horizon():
    p = build_problem(dense_instance(1), 12)
    one = solve(p, "bnb")
    two = solve(p, "bnb", options=SolveOptions(threads=2))
    assert two.status.value == one.status.value == "optimal"
    assert two.objective == pytest.approx(one.objective, rel=1e-12)
    assert sum(two.extra["worker_nodes"]) == two.nodes and len(two.extra["worker_nodes"]) == 2


def test_two_workers_on_the_time_limit_are_honest():
    p = build_problem(dense_instance(0), 20)
    r = solve(p, "bnb", options=SolveOptions(threads=2, time_limit=1.0))
    assert r.status.value == "feasible" and r.termination.value == "time_limit"
    assert r.objective <= r.bound <= r.extra["root_bound"] + 1e-12


def test_cli_threads_for_bnb(capsys):
    assert main(["solve", "--instance", "scattered", "--seed", "3", "-K", "8", "--solver", "bnb", "--threads", "2",
                 "--json"]) == 0
    assert '"status": "optimal"' in capsys.readouterr().out
