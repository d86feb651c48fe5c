import pytest

from uavsearch.solvers import backend_names
from uavsearch.solvers import get_backend_class

#: Every MILP backend of the conformance suite (the oracle is not under test).
MILP_BACKENDS = [n for n in backend_names() if not get_backend_class(n).native]
#: Native exact solvers under test (the enumerator is the oracle, not a subject).
NATIVE_BACKENDS = [n for n in backend_names() if get_backend_class(n).native and n != "enumerate"]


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
    """The enumeration optimum of a case, computed once per (case, turns)."""
    from uavsearch.solvers.enumeration import enumerate_optimum

    cache = {}

    def get(case_id, problem, turns):
        if (case_id, turns) not in cache:
            cache[case_id, turns] = enumerate_optimum(problem, turns)
        return cache[case_id, turns]

    return get
