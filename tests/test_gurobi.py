"""The Gurobi backend (optional: ``pip install "uavsearch[gurobi]"``): the same spec as every backend, its status
table, and a size-limited licence that refuses large models up front instead of failing in the solver."""

import pytest

gp = pytest.importorskip("gurobipy")

from uavsearch.errors import ModelTooLarge  # noqa: E402
from uavsearch.problem import build_problem  # noqa: E402
from uavsearch.scenario import dense_instance, scattered_instance  # noqa: E402
from uavsearch.solvers import SolveOptions, solve  # noqa: E402
from uavsearch.solvers.gurobi import GUROBI_TERMINATION, SIZE_LIMIT, licence_kind  # noqa: E402
from uavsearch.solvers.result import Termination  # noqa: E402


def test_gurobi_gives_the_same_optimum_as_bnb_and_says_which_licence():
    p = build_problem(scattered_instance(3), 4)
    r = solve(p, "gurobi", "paper-corrected", SolveOptions(rel_gap=0.0))
    assert r.status.value == "optimal" and r.termination == Termination.OPTIMAL
    assert r.objective == pytest.approx(solve(p, "bnb").objective, rel=1e-9)
    assert r.extra["licence"] in ("size-limited", "full") and r.solver_version


def test_a_model_over_the_size_limited_licence_is_refused_with_its_size():
    if licence_kind() != "size-limited":
        pytest.skip("a full Gurobi licence is installed")
    p = build_problem(dense_instance(0), 10)
    with pytest.raises(ModelTooLarge, match=f"at most {SIZE_LIMIT}"):
        solve(p, "gurobi", "flow")


def test_the_status_table_maps_every_limit_honestly():
    assert GUROBI_TERMINATION[9] == Termination.TIME_LIMIT
    assert GUROBI_TERMINATION[2] == Termination.OPTIMAL
    assert GUROBI_TERMINATION[11] == Termination.INTERRUPTED


def test_a_bad_gurobi_parameter_is_refused_naming_it():
    from uavsearch.errors import InputError

    p = build_problem(scattered_instance(3), 3)
    with pytest.raises(InputError, match="solver_option"):
        solve(p, "gurobi", options=SolveOptions(solver_options={"NoSuchParam": 1}))
