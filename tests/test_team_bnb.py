"""The native joint branch and bound for teams equals exhaustive enumeration, and its statuses are honest."""

from __future__ import annotations

import pytest
from cases import CASES

from uavsearch.problem import FreeStart, Relocation, StartState
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.result import SolveOptions
from uavsearch.solvers import solve
from uavsearch.native.team import TeamBranchAndBound


def _variants(case):
    """Teams built on a conformance case: twins with its start, two start states, mixed platforms, three."""
    p = case.problem()
    sc, st = p.scenario, p.start
    if isinstance(st, StartState):
        other = StartState(st.x + sc.platform.speed, st.y, (st.heading_deg + 120) % 360)
        return [("same-state", [sc.platform] * 2, [st, st], 3), ("two-states", [sc.platform] * 2, [st, other], 3)]
    if isinstance(st, Relocation):
        return [("reloc+free", [sc.platform] * 2, [st, FreeStart()], 3)]
    other = Platform(kind="rotary-wing" if sc.platform.is_fixed_wing else "fixed-wing", speed=sc.platform.speed)
    return [("twins", [sc.platform] * 2, None, 3),
            ("mixed", [sc.platform, other], None, 3), ("three", [sc.platform] * 3, None, 2)]


def _params():
    out = []
    for c in CASES:                          # the maps of small total mass (scaled) included: exact at any scale
        for name, plats, starts, K in _variants(c):
            for sep in (True, False):
                quick = sep and name in ("twins", "same-state", "mixed") and c.id.endswith(("-s1", "-s7"))
                out.append(pytest.param(c, plats, starts, K, sep, id=f"{c.id}-{name}-K{K}-{'sep' if sep else 'nosep'}",
                                        marks=() if quick else pytest.mark.slow))
    return out


@pytest.mark.parametrize("case,platforms,starts,K,separation", _params())
def test_team_bnb_equals_enumeration(case, platforms, starts, K, separation):
    team = build_team(case.problem().scenario, platforms, K, starts, separation=separation)
    best = solve(team, "enumerate")
    r = solve(team, "bnb")
    assert r.status.value == best.status.value == "optimal", r.message
    assert r.objective == pytest.approx(best.objective, rel=1e-9, abs=1e-12)
    assert r.bound == pytest.approx(r.objective) and team.check(r.walks) == []
    assert r.objective >= r.extra["sequential_objective"] - 1e-12
    assert r.extra["root_bound"] >= r.objective - 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_team_bnb_equals_highs_beyond_enumeration(seed):
    """K = 5 on the paper's dense map: too many combinations to enumerate; the joint flow model on HiGHS agrees."""
    team = build_team(dense_instance(seed), [Platform(), Platform()], 5, dilated=False)
    r = solve(team, "bnb")
    h = solve(team, "highs", "flow")
    assert r.status.value == h.status.value == "optimal"
    assert r.objective == pytest.approx(h.objective, rel=1e-6)


def test_symmetry_and_prices_change_the_search_not_the_optimum():
    team = build_team(dense_instance(3), [Platform(), Platform()], 4, dilated=False)
    runs = {}
    for kw in ({}, {"symmetry": False}, {"symmetry": "roots"}, {"priced": False}, {"price_search": "all"},
               {"node_price_depth": 1}, {"node_price_depth": 10, "node_price_iterations": 3, "price_search": "all"}):
        s = TeamBranchAndBound(team, **kw)
        finished, bound = s.solve()
        assert finished
        runs[tuple(kw.items())] = (s.best_value, s.nodes)
    values = [v for v, _ in runs.values()]
    assert max(values) - min(values) <= 1e-12
    nodes = {k: n for k, (_, n) in runs.items()}
    # without symmetry the mirror images are searched too (either rule: coverage order, the default, or roots)
    assert nodes[(("symmetry", False),)] > max(nodes[()], nodes[(("symmetry", "roots"),)])


def test_time_limit_is_never_optimal_and_the_bound_is_a_bound():
    team = build_team(dense_instance(0), [Platform(), Platform()], 10, dilated=False)
    r = solve(team, "bnb", options=SolveOptions(time_limit=0.5))
    assert r.status.value == "feasible" and r.message == "time limit reached"
    assert team.check(r.walks) == [] and r.objective >= r.extra["sequential_objective"] - 1e-12
    assert r.bound >= r.objective and r.bound <= r.extra["root_bound"] + 1e-12
    g = solve(build_team(dense_instance(0), [Platform(), Platform()], 4, dilated=False), "bnb",
                   options=SolveOptions(rel_gap=0.05))
    assert g.status.value == "feasible" and g.bound >= g.objective * 1.05 - 1e-12


@pytest.mark.parametrize("variant", [{"symmetry": False}, {"symmetry": "roots"}, {"symmetry": "coverage"},
                                     {"priced": False}, {"price_search": "all"}, {"node_price_depth": 1},
                                     {"node_price_depth": 10, "node_price_iterations": 3}])
def test_every_search_variant_equals_enumeration(variant):
    """Each idea switched off (or on everywhere) on three small teams: the same optimum as enumeration."""
    for c in [c for c in CASES if c.id.endswith(("-s1", "-s5", "-s8")) and c.start == "free"][:3]:
        sc = c.problem().scenario
        team = build_team(sc, [sc.platform] * 2, 3)
        best = solve(team, "enumerate")
        s = TeamBranchAndBound(team, **variant)
        finished, _ = s.solve()
        assert finished and s.best_value == pytest.approx(best.objective, rel=1e-9), c.id


def test_two_workers_plan_a_team_as_one_does():
    from uavsearch.native.parallel import can_fork

    if not can_fork():
        pytest.skip("the parallel search forks")
    for c in [c for c in CASES if c.id.endswith(("-s1", "-s5", "-s8")) and c.start == "free"][:3]:
        sc = c.problem().scenario
        team = build_team(sc, [sc.platform] * 2, 3)
        best = solve(team, "enumerate")
        r = solve(team, "bnb", options=SolveOptions(threads=2))
        assert r.status.value == "optimal" and r.objective == pytest.approx(best.objective, rel=1e-9), c.id
        assert team.check(r.walks) == [] and r.extra["workers"] == 2
    team = build_team(dense_instance(0), [Platform(), Platform()], 10, dilated=False)
    r = solve(team, "bnb", options=SolveOptions(threads=2, time_limit=1.0))
    assert r.status.value == "feasible" and r.objective <= r.bound <= r.extra["root_bound"] + 1e-12


def _compiled_params():
    out = []
    for c in CASES:
        for name, plats, starts, K in _variants(c):
            quick = name in ("twins", "same-state", "two-states", "mixed") and c.id.endswith(("-s1", "-s2", "-s8"))
            out.append(pytest.param(c, plats, starts, K, id=f"{c.id}-{name}-K{K}",
                                    marks=() if quick else pytest.mark.slow))
    return out


@pytest.mark.parametrize("case,platforms,starts,K", _compiled_params())
def test_compiled_last_aircraft_search_is_the_python_search(case, platforms, starts, K):
    """The last aircraft's search compiled (the default) visits the same nodes as the Python one, separation
    (forbidden waypoints) included, and both equal enumeration."""
    from uavsearch.native import jit as _dp_kernels

    if not _dp_kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    team = build_team(case.problem().scenario, platforms, K, starts, separation=True)
    best = solve(team, "enumerate")
    runs = []
    for compiled in (True, False):
        s = TeamBranchAndBound(team, compiled=compiled)
        finished, _ = s.solve()
        assert finished
        runs.append((s.best_value, s.nodes))
        if best.objective is None:
            assert s.best_paths is None
        else:
            assert s.best_value == pytest.approx(best.objective, rel=1e-9, abs=1e-12)
    assert runs[0][1] == runs[1][1]


def test_compiled_last_aircraft_search_on_the_dense_map():
    """Two fixed wings at K = 6 on the paper's dense map: the same nodes compiled or not, and separation kept."""
    from uavsearch.native import jit as _dp_kernels

    if not _dp_kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    team = build_team(dense_instance(1), [Platform(), Platform()], 6, dilated=False)
    c, py = TeamBranchAndBound(team, compiled=True), TeamBranchAndBound(team, compiled=False)
    assert c.solve()[0] and py.solve()[0]
    assert c.nodes == py.nodes and c.best_value == pytest.approx(py.best_value, rel=1e-12)
    r = solve(team, "bnb")
    assert team.check(r.walks) == [] and r.objective == pytest.approx(c.best_value, rel=1e-12)
