import numpy as np
import pytest

from cases import CASES
from uavsearch.errors import InputError
from uavsearch.graphs import hex_lattice
from uavsearch.models import FORMULATIONS, build_spec
from uavsearch.problem import StartState, build_problem, make_walk
from uavsearch.scenario import Drift, Platform, Scenario
from uavsearch.solvers import SolveOptions, solve


@pytest.fixture(scope="module")
def problem():
    return next(c for c in CASES if c.id == "fixed-wing-dense-l4-free-s1").problem()


def test_summary_names_every_equation(problem):
    spec = build_spec(problem, "paper-corrected")
    text = spec.summary()
    for eq in ("(10)", "(11)", "(12)", "(13)", "(14)", "(17)"):
        assert eq in text
    assert spec.size().nonzeros == sum(f.nnz for f in spec.families)
    assert spec.size().constraints == sum(f.rows for f in spec.families)


def test_family_sizes_follow_the_equations(problem):
    spec = build_spec(problem, "paper-corrected")
    fam = {f.name: f for f in spec.families}
    n, K, E = problem.n, problem.K, problem.elements.num_elements
    assert fam["coverage"].rows == E
    assert fam["one_node_per_step"].rows == K
    assert fam["adjacency"].rows == (K - 1) * n
    assert fam["kinematics"].rows == (K - 2) * n
    abar = n * n - problem.adjacency.nnz
    assert fam["adjacency"].nnz == (K - 1) * (n + abar)


def test_variable_lookup_round_trips(problem):
    spec = build_spec(problem)
    for j in (0, 17, spec.num_vars - 1):
        assert spec.variable(spec.variable_name(j)) == j
    with pytest.raises(InputError, match="variable"):
        spec.variable("nope[1]")


def test_enumerated_optimum_is_feasible_in_the_spec(problem, oracle):
    best, walk, _ = oracle("fixed-wing-dense-l4-free-s1", problem)
    pos = {int(v): i for i, v in enumerate(problem.nodes)}
    for name in FORMULATIONS:
        spec = build_spec(problem, name)
        x = spec.encode_walk([k for k, _ in walk], [pos[v] for _, v in walk])
        assert spec.violation(x) == 0
        assert spec.objective_value(x) == pytest.approx(best, abs=1e-12)
        w = spec.decode(x)
        assert list(zip(w.steps, w.nodes)) == walk


@pytest.mark.parametrize("fmt", [pytest.param("mps", marks=pytest.mark.slow), pytest.param("lp", marks=pytest.mark.slow)])
def test_export_is_read_back_with_the_same_optimum(problem, tmp_path, fmt):
    from uavsearch._highs import PRESOLVE_ENUMERATION_OFF, new_highs

    spec = build_spec(problem)
    path = spec.write(tmp_path / f"m.{fmt}")
    h = new_highs()
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("presolve_rule_off", PRESOLVE_ENUMERATION_OFF)   # HiGHS's wrong-optimum rule (test_solver_bugs)
    h.readModel(str(path))
    h.run()
    direct = solve(problem, "bnb")
    assert h.getInfo().objective_function_value == pytest.approx(direct.objective, abs=1e-9)
    assert h.getLp().num_col_ == spec.num_vars and h.getLp().num_row_ == spec.num_rows
    text = path.read_text()
    assert "z_v_1_" in text and "coverage_0" in text


def _back_flight_instance():
    """Mass sits only behind the platform: flying straight back is the only way to see it."""
    prior = np.zeros((16, 24))
    prior[6:9, 2:5] = 0.1
    prior[6:9, 20:23] = 0.01
    sc = Scenario(prior=prior, drift=Drift(0, 0), platform=Platform("fixed-wing"))
    lat = hex_lattice(24, 16, 4.0)
    v, _ = lat.nearest(8, 7.5)
    return build_problem(sc, K=2, start=StartState(float(lat.x[v]), float(lat.y[v]), 0.0), tau=0.0)


def test_printed_14_allows_a_back_flight_that_the_corrected_14_forbids():
    p = _back_flight_instance()
    prev, v0 = p.start_nodes
    back = make_walk(p, [1, 2], [prev, int(p.structure.neighbours[prev, 3])])
    printed, corrected = build_spec(p, "paper"), build_spec(p, "paper-corrected")
    x = printed.encode(back)
    assert printed.violation(x) == 0          # (14) as printed: 0 + 1 <= 1
    y = corrected.encode(back)
    assert corrected.violation(y) == 1.0       # the closed neighbourhood catches it
    kin = next(f for f in corrected.families if f.name == "kinematics")
    assert (kin.A @ y > kin.upper).any()
    r_printed = solve(p, "highs", "paper", SolveOptions(rel_gap=0.0))
    r_fixed = solve(p, "highs", "paper-corrected", SolveOptions(rel_gap=0.0))
    assert r_printed.walk.nodes[0] == p.nodes[prev]   # it flies back to v_-1
    assert r_printed.objective > r_fixed.objective + 0.1
