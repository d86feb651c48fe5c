import pytest

from uavsearch.errors import ModelTooLarge
from uavsearch.solvers import backend_names
from uavsearch.solvers import get_backend_class
from uavsearch.solvers.registry import OPTIONAL

#: Every MILP backend of the conformance suite (the oracle is not under test); an optional one (Gurobi) when
#: it is installed.
MILP_BACKENDS = [n for n in backend_names() if not get_backend_class(n).native
                 and (n not in OPTIONAL or get_backend_class(n).available())]


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A backend that cannot take a case's model here (Gurobi's size-limited licence) skips it, saying why:
    the conformance run names what it did not cover instead of failing on it."""
    outcome = yield
    rep = outcome.get_result()
    if call.excinfo is not None and call.excinfo.errisinstance(ModelTooLarge) and rep.failed:
        rep.outcome = "skipped"
        rep.longrepr = (str(item.path), item.location[1] or 0, f"Skipped: {call.excinfo.value}")
#: Native exact solvers under test (the enumerator is the oracle, not a subject).
NATIVE_BACKENDS = [n for n in backend_names() if get_backend_class(n).native and n != "enumerate"
                   and not get_backend_class(n).heuristic]
#: heuristics: a plan, never a proof (tested for honesty, not against the optimum)
HEURISTIC_BACKENDS = [n for n in backend_names() if get_backend_class(n).heuristic]


@pytest.fixture(scope="session", autouse=True)
def _native_kernels():
    """Under pytest-xdist, each worker loads the native kernels at its start, taking the groups in another order
    (uavsearch.native.warmup): on a fresh install the workers divide numba's compile between them (each group
    under a file lock) instead of each compiling all of it inside whichever test comes first (measured on this
    2-core machine: the quick suite's cold run 198 s, of which about 55 s were compiling)."""
    import os

    worker = os.environ.get("PYTEST_XDIST_WORKER", "")
    if worker.startswith("gw"):
        from uavsearch.native.warmup import warm_up

        warm_up(order=int(worker[2:]))


@pytest.fixture(scope="session")
def problems():
    """Build each standard case once per session."""
    cache = {}

    def get(case):
        if case.id not in cache:
            cache[case.id] = case.problem()
        return cache[case.id]

    return get


@pytest.fixture(scope="session")
def oracle():
    """The enumeration optimum of a case, computed once per (case, turn rule): ``oracle(id, problem)`` enumerates
    under ``problem.turns`` (``problem.with_turns(PRINTED_14_TURNS)`` for the printed eq. 14)."""
    from uavsearch.solvers.enumeration import enumerate_optimum

    cache = {}

    def get(case_id, problem):
        if (case_id, problem.turns) not in cache:
            cache[case_id, problem.turns] = enumerate_optimum(problem)
        return cache[case_id, problem.turns]

    return get


@pytest.fixture(scope="session")
def full_memory(problems, oracle):
    """``full_memory(case)``: the case's problem, its enumerated optimum, its operators and the words of memory that
    hold every element, for the element-memory DPs' "every element remembered is the optimum" tests (skips a case
    with more elements than 8 words hold)."""
    from uavsearch.native.bounds import StateBound

    def get(case):
        p = problems(case)
        bm = StateBound(p)
        if bm.E > 64 * 8:
            pytest.skip("more elements than 8 words of memory")
        return p, oracle(case.id, p)[0], bm, -(-bm.E // 64)

    return get
