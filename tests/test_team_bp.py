"""Branch and price on the team's master: a bound at every stop, and, closed, the optimum of the team with
separation relaxed (what the master relaxes), on enumerated cases."""

from __future__ import annotations

import re

import pytest
from cases import CASES

import numpy as np

from uavsearch.native.team_bp import support_value, team_bp_bound
from uavsearch.native.team_lp import team_lp_bound
from uavsearch.problem import FreeStart
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers import solve
from uavsearch.solvers.team import sequential

PICK = [c for c in CASES if c.id.endswith(("free-s1", "state-s2", "reloc-s5", "free-s7", "scaled1e-06-s22"))]
CASES_MARKED = [pytest.param(c, id=c.id, marks=() if i == 0 else pytest.mark.slow) for i, c in enumerate(PICK)]


def _teams(case, separation=True):
    p = case.problem()
    sc = p.scenario
    other = Platform(kind="rotary-wing" if sc.platform.is_fixed_wing else "fixed-wing", speed=sc.platform.speed)
    yield "twins", build_team(sc, [sc.platform] * 2, 3, [p.start] * 2, separation=separation)
    yield "mixed", build_team(sc, [sc.platform, other], 3, [p.start, FreeStart()], separation=separation)
    yield "three", build_team(sc, [sc.platform] * 3, 2, [p.start] * 3, separation=separation)


def _plan(team):
    seq = sequential(team)
    return seq, [[(wp.k, m.index_of(wp.node)) for wp in w.waypoints] for m, w in zip(team.members, seq.walks)]


@pytest.mark.parametrize("case", CASES_MARKED)
def test_the_closed_tree_is_the_optimum_without_separation(case):
    """Closed, the tree's bound is the enumerated optimum of the team without separation (the relaxation it
    solves), so at least the optimum with it; never above the root master's bound."""
    for (name, team), (_, free) in zip(_teams(case), _teams(case, separation=False)):
        scale = float(team.weights.sum())
        relaxed = solve(free, "enumerate").objective
        best = solve(team, "enumerate").objective
        seq, plan = _plan(team)
        r = team_bp_bound(team, plan=plan)
        assert r.converged and r.open == 0, name
        assert r.bound == pytest.approx(relaxed, rel=1e-6, abs=1e-9 * scale), name
        assert r.bound >= best - 1e-9 * scale
        assert r.value == pytest.approx(seq.objective, rel=1e-12, abs=1e-15)
        assert r.root_bound <= team_lp_bound(team, plan=plan).bound * (1 + 1e-6) + 1e-12 * scale
        assert r.bound <= r.root_bound * (1 + 1e-9) + 1e-12 * scale


def test_both_branchings_close_on_the_relaxed_optimum():
    """Branching on blocks of alike aircraft first (the default) and on single members from the root (the first
    version) close on the same relaxed optimum; on alike aircraft the default branches on a whole block."""
    case = PICK[0]
    for (name, team), (_, free) in zip(_teams(case), _teams(case, separation=False)):
        relaxed = solve(free, "enumerate").objective
        _, plan = _plan(team)
        by = {br: team_bp_bound(team, plan=plan, branching=br) for br in ("group", "member")}
        for br, r in by.items():
            assert r.converged and r.bound == pytest.approx(relaxed, rel=1e-6), (name, br)
        assert by["member"].branchings["group"] == 0
        if name != "mixed" and by["group"].nodes > 1:
            assert by["group"].branchings["group"] > 0, name


def test_a_plan_of_the_support_is_found_and_the_sees_rows_are_kept():
    """support_value: the best union of |b| support columns per block (a walk may be flown twice), the node's
    "sees" rows met, None beyond the limit of choices."""
    w = np.array([4.0, 2.0, 1.0, 0.5])
    cols = [(0, np.array([0, 1])), (0, np.array([0, 2])), (0, np.array([3])), (0, np.array([1, 2]))]
    x = np.array([0.5, 0.5, 0.5, 0.5])
    assert support_value(((0, 1),), cols, x, w, ()) == pytest.approx(7.0)        # {0,1} + {0,2} or {0,1} + {1,2}
    assert support_value(((0,),), cols, x, w, ()) == pytest.approx(6.0)           # one member: {0,1}
    assert support_value(((0,),), cols, x, w, (((0,), 3),)) == pytest.approx(0.5)  # it must see element 3
    x0 = np.array([0.5, 0.0, 0.5, 0.5])                                            # {0,2} not in the support
    assert support_value(((0, 1),), cols, x0, w, ()) == pytest.approx(7.0)        # {0,1} + {1,2}
    two = [(0, np.array([0])), (1, np.array([1])), (1, np.array([0, 2]))]
    assert support_value(((0,), (1,)), two, np.ones(3), w, ()) == pytest.approx(6.0)
    assert support_value(((0,), (1,)), two, np.ones(3), w, (((1,), 2),)) == pytest.approx(5.0)   # 1 flies {0,2}
    assert support_value(((0,), (1,)), two, np.ones(3), w, (((0, 1), 2),)) == pytest.approx(5.0)
    assert support_value(((0, 1),), cols, x, w, (), limit=5) is None               # 10 choices of two of four
    assert support_value(((0,), (1,)), cols, x, w, ()) is None                     # block 1 has no column


def test_without_a_plan_the_tree_still_closes_on_the_relaxed_optimum():
    case = PICK[0]
    _, free = next(iter(_teams(case, separation=False)))
    r = team_bp_bound(free)
    assert r.converged and r.bound == pytest.approx(solve(free, "enumerate").objective, rel=1e-6)


@pytest.mark.slow
def test_a_stopped_tree_is_still_a_bound():
    """At any limit (a few nodes, or a few seconds) the tree's bound stays above the proved optimum."""
    team = build_team(dense_instance(1), [Platform(), Platform()], 6, dilated=False)
    opt = solve(team, "bnb").objective
    _, plan = _plan(team)
    for kw in ({"max_nodes": 1}, {"max_nodes": 3}, {"time_limit": 1.0}):
        r = team_bp_bound(team, plan=plan, **kw)
        assert r.bound >= opt - 1e-12, kw
        assert r.value <= opt + 1e-12
    full = team_bp_bound(team, plan=plan, max_nodes=1)
    assert full.nodes == 1 and full.bound == pytest.approx(team_lp_bound(team, plan=plan).bound, rel=1e-6)


def test_bad_arguments_are_refused_naming_the_field():
    from uavsearch.errors import InputError

    team = build_team(dense_instance(0), [Platform(), Platform()], 3, dilated=False)
    for kw, field in (({"time_limit": -1}, "time_limit"), ({"max_nodes": 0}, "max_nodes"),
                      ({"plan": [[(1, 10**9)], []]}, "plan[0].node"), ({"rel_tol": 2}, "rel_tol")):
        with pytest.raises(InputError, match="^" + re.escape(field)):
            team_bp_bound(team, **kw)
