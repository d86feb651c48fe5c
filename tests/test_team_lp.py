"""The team's set-packing master (column generation priced exactly by bnb) is a bound, and tighter than the
team search's root bound; the coordinate ascent on a team plan stays feasible and never loses coverage."""

from __future__ import annotations

import pytest
from cases import CASES

from uavsearch.native.team_lp import groups_of, team_lp_bound
from uavsearch.problem import FreeStart
from uavsearch.problem.team import build_team, team_of
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers import solve
from uavsearch.solvers.team import ASCENT_ROUNDS, ascent, sequential

PICK = [c for c in CASES if c.id.endswith(("free-s1", "state-s2", "reloc-s5", "free-s7", "scaled1e-06-s22"))]
#: the quick suite runs the first case; the slow set all of them
CASES_MARKED = [pytest.param(c, id=c.id, marks=() if i == 0 else pytest.mark.slow) for i, c in enumerate(PICK)]


def _teams(case):
    p = case.problem()
    sc = p.scenario
    other = Platform(kind="rotary-wing" if sc.platform.is_fixed_wing else "fixed-wing", speed=sc.platform.speed)
    yield "twins", build_team(sc, [sc.platform] * 2, 3, [p.start] * 2)
    yield "mixed", build_team(sc, [sc.platform, other], 3, [p.start, FreeStart()], separation=False)
    yield "three", build_team(sc, [sc.platform] * 3, 2, [p.start] * 3)


def _plan(team):
    seq = sequential(team)
    return seq, [[(wp.k, m.index_of(wp.node)) for wp in w.waypoints] for m, w in zip(team.members, seq.walks)]


@pytest.mark.slow
@pytest.mark.parametrize("case", PICK, ids=lambda c: c.id)
def test_the_master_bounds_the_enumerated_optimum_and_its_plans_are_real(case):
    for name, team in _teams(case):
        best = solve(team, "enumerate")
        scale = float(team.weights.sum())
        seq, plan = _plan(team)
        r = team_lp_bound(team, plan=plan)
        assert r.converged, name
        assert r.bound >= best.objective - 1e-9 * scale, name              # a bound, separation relaxed
        assert r.lp_value <= r.bound + 1e-9 * scale
        assert r.value == pytest.approx(seq.objective, rel=1e-12, abs=1e-15)   # the plan it certifies
        assert r.gap >= -1e-9
        # the master's prices are exact (bnb): never above the team search's root bound
        assert r.bound <= solve(team, "bnb").extra["root_bound"] + 1e-9 * scale


@pytest.mark.parametrize("case", CASES_MARKED[:3])
def test_for_one_aircraft_the_master_is_the_optimum(case):
    """A mixture of one aircraft's walks is worth at most its best walk: the master's bound is the optimum."""
    p = case.problem()
    team = team_of([p])
    r = team_lp_bound(team)
    opt = solve(p, "bnb").objective
    assert r.converged
    assert r.bound == pytest.approx(opt, rel=1e-6, abs=1e-12 * float(team.weights.sum()))


def test_groups_are_the_interchangeable_aircraft():
    sc = dense_instance(0)
    team = build_team(sc, [Platform(), Platform(kind="rotary-wing"), Platform()], 3, dilated=False)
    assert groups_of(team) == [[0, 2], [1]]


@pytest.mark.slow
def test_a_stopped_master_still_gives_a_bound_and_a_plan():
    team = build_team(dense_instance(1), [Platform(), Platform()], 6, dilated=False)
    opt = solve(team, "bnb").objective
    _, plan = _plan(team)
    short = team_lp_bound(team, plan=plan, max_iterations=2)
    assert not short.converged and short.iterations == 2
    assert short.bound >= opt - 1e-12 and short.value <= opt + 1e-12


@pytest.mark.parametrize("case", CASES_MARKED)
def test_ascent_keeps_the_plan_feasible_and_never_loses(case):
    for name, team in _teams(case):
        seq, _ = _plan(team)
        best = solve(team, "enumerate").objective
        walks, value, rounds = ascent(team, seq.walks)
        assert team.check(walks) == [], name
        assert value == pytest.approx(team.objective(walks), rel=1e-12, abs=1e-15)
        assert seq.objective * (1 - 1e-12) <= value <= best * (1 + 1e-12) + 1e-15, name
        assert 1 <= rounds


@pytest.mark.parametrize("case", CASES_MARKED)
def test_the_pair_ascent_ends_where_no_pair_can_do_better(case):
    """ascent(block=2) re-plans every pair jointly: its plan is feasible, never worse than the one given, at most the
    enumerated optimum, and (when it stops by itself) a local optimum: no pair re-planned on what the others leave
    covers more.  A team no larger than the block is the joint solve's work and comes back as it was."""
    from uavsearch.solvers.team import _replan

    for name, team in _teams(case):
        seq, _ = _plan(team)
        walks, value, rounds = ascent(team, seq.walks, block=2)
        if len(team.members) <= 2:
            assert (walks, rounds) == (list(seq.walks), 0), name
            continue
        best = solve(team, "enumerate").objective
        assert team.check(walks) == [], name
        assert seq.objective * (1 - 1e-12) <= value <= best * (1 + 1e-12) + 1e-15, name
        assert value == pytest.approx(team.objective(walks), rel=1e-12, abs=1e-15)
        assert 1 <= rounds
        if rounds == ASCENT_ROUNDS:
            continue                                   # stopped by its round limit: no local optimum promised
        for ids in [(0, 1), (0, 2), (1, 2)]:
            new = _replan(team, walks, ids, None)
            cand = list(walks)
            for j, w in zip(ids, new):
                cand[j] = w
            assert team.objective(cand) <= value * (1 + 1e-12) + 1e-15, (name, ids)


def test_the_pair_ascent_lifts_three_aircraft_above_the_single_ascent():
    """Scattered-3, three fixed wings, K = 6 (measured: 0.49275 -> 0.50725): the sequential plan, which no aircraft
    alone can improve, is improved by re-planning a pair jointly."""
    from uavsearch.scenario import scattered_instance

    team = build_team(scattered_instance(3), [Platform()] * 3, 6, dilated=False)
    seq, _ = _plan(team)
    one, v1, _ = ascent(team, seq.walks)
    assert v1 == pytest.approx(seq.objective, rel=1e-12)
    two, v2, _ = ascent(team, one, block=2)
    assert team.check(two) == [] and v2 > v1 * (1 + 1e-3)
    assert v2 == pytest.approx(team.objective(two), rel=1e-12)


@pytest.mark.slow
def test_a_stopped_team_search_is_certified_by_the_master():
    """The team bnb stopped at its share of the limit: the bound of branch and price on the master comes in (its
    root is the master), and it is still a bound."""
    from uavsearch.solvers.result import SolveOptions

    team = build_team(dense_instance(0), [Platform(), Platform()], 10, dilated=False)
    opt = solve(team, "bnb")
    r = solve(team, "bnb", options=SolveOptions(time_limit=4))
    assert opt.status.value == "optimal" and r.status.value == "feasible"
    master = r.extra["team_bp"]
    assert r.bound == min(master["bound"], master["search_bound"])
    assert master["bound"] <= master["root_bound"] + 1e-12 and master["nodes"] >= 1
    assert opt.objective - 1e-12 <= master["bound"] and opt.objective - 1e-12 <= r.bound
    assert r.bound <= r.extra["root_bound"] + 1e-12 and team.check(r.walks) == []


def test_solve_root_lp_certifies_a_teams_plan_in_the_json(capsys):
    """``solve --root-lp`` on a team: the master's record certifies the plan that was printed."""
    import json

    from uavsearch.cli import main

    assert main(["solve", "--instance", "scattered", "--seed", "3", "-K", "3", "--aircraft", "2", "--root-lp",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    rec = d["team_lp"]
    assert rec["converged"] and rec["plan_value"] == pytest.approx(d["objective"], rel=1e-12)
    assert rec["bound"] >= d["objective"] - 1e-12 and rec["gap"] == pytest.approx(
        (rec["bound"] - rec["plan_value"]) / rec["plan_value"])
