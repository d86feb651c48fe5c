"""Rank-1 cuts on element triples for the team's master: the pricing under cuts is exact (against enumeration of
every walk), every plan meets every cut, and the cut master's bound is a bound, no looser than the master without
cuts."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp
from cases import CASES

from uavsearch.native.bounds import StateBound
from uavsearch.native.team_cuts import CutPricing, cut_value, separate, team_cut_bound
from uavsearch.native.team_lp import _Group, team_lp_bound
from uavsearch.problem.elements import Elements
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers import solve
from uavsearch.solvers.enumeration import _enumerate

#: every conformance case (rotary/fixed wing, free/state start, relocation, maps of mass 1e-3 and 1e-6)
PRICING = list(CASES)
PRICING_MARKED = [pytest.param(c, id=c.id, marks=() if i < 3 else pytest.mark.slow) for i, c in enumerate(PRICING)]


def _walk_values(p, pi, cuts, sigma):
    """``f(W)`` of every feasible walk, by enumeration (no search)."""
    bm = StateBound(p)
    pos = {int(v): i for i, v in enumerate(p.nodes)}
    values = []
    for walk in _enumerate(p):
        seen = np.unique(np.concatenate([bm.seen(k, pos[v]) for k, v in walk]))
        values.append(float(pi[seen].sum() + sigma @ cut_value(seen, cuts)))
    return np.asarray(values)


def _random_cuts(rng, p, n):
    """``n`` triples of the heavier elements (the ones a walk sees together) and their duals."""
    w = p.elements.weights
    top = np.argsort(-w, kind="stable")[:max(6, min(30, w.size))]
    cuts = np.array([np.sort(rng.choice(top, 3, replace=False)) for _ in range(n)], dtype=np.int64)
    return cuts, rng.uniform(0, 1, n) * float(w.max()) * rng.choice([0.0, 1.0, 3.0], n)


@pytest.mark.parametrize("case", PRICING_MARKED)
def test_the_pricing_under_cuts_is_the_best_walk_of_all(case):
    p = case.problem()
    rng = np.random.default_rng(abs(hash(case.id)) % 2**32)
    w = p.elements.weights
    scale = float(w.sum())
    for trial in range(3):
        pi = w * rng.uniform(0, 1, w.size) * (rng.uniform(size=w.size) < 0.7)
        cuts, sigma = _random_cuts(rng, p, [1, 4, 12][trial])
        values = _walk_values(p, pi, cuts, sigma)
        M = sp.csr_matrix((np.ones(cuts.size), (cuts.ravel(), np.repeat(np.arange(len(cuts)), 3))),
                          shape=(w.size, len(cuts)))
        upper = pi + M @ sigma
        priced = replace(p, elements=Elements(cells=p.elements.cells, weights=upper, location=p.elements.location))
        bb = CutPricing(priced, pi, M, sigma)
        finished, pending = bb.solve(1)
        assert finished
        assert bb.best_value == pytest.approx(values.max(), rel=1e-9, abs=1e-12 * scale), trial
        assert bb.path_value(bb.best_path) == pytest.approx(bb.best_value, rel=1e-12, abs=1e-15 * scale)
        assert bb.proved_bound(finished, True, pending) >= values.max() - 1e-12 * scale


def _teams():
    """Small teams whose optimum enumeration gives (twins, three alike, one of each kind)."""
    for case in [c for c in CASES if c.id.endswith(("free-s1", "free-s7", "free-scaled1e-06-s22"))][:3]:
        sc = case.problem().scenario
        other = Platform(kind="rotary-wing" if sc.platform.is_fixed_wing else "fixed-wing", speed=sc.platform.speed)
        yield f"{case.id}-twins", build_team(sc, [sc.platform] * 2, 3)
        yield f"{case.id}-three", build_team(sc, [sc.platform] * 3, 2)
        yield f"{case.id}-mixed", build_team(sc, [sc.platform, other], 3, separation=False)


TEAMS = list(_teams())


#: the quick suite runs the first team; the slow set all of them
TEAMS_MARKED = [pytest.param(name, team, id=name, marks=() if i == 0 else pytest.mark.slow)
                for i, (name, team) in enumerate(TEAMS)]


@pytest.mark.parametrize("name,team", TEAMS_MARKED)
def test_the_cut_master_bounds_the_enumerated_optimum(name, team):
    best = solve(team, "enumerate")
    scale = float(team.weights.sum())
    r = team_cut_bound(team, rounds=3)
    base = team_lp_bound(team)
    assert r.converged
    assert best.objective - 1e-9 * scale <= r.bound <= base.bound + 1e-9 * scale
    assert r.without_cuts == pytest.approx(base.bound, rel=1e-6, abs=1e-9 * scale)
    if r.without_cuts > best.objective * (1 + 1e-6):
        assert r.rounds and r.rounds[0]["cuts"] > 0                 # a fractional master gets cuts
    # every cut holds for the enumerated optimal plan: sum_T y <= 1 + sum_a ceil(|W_a & T| / 2)
    seen = [_Group(team, [i]).seen([(wp.k, wp.node) for wp in walk.waypoints]) for i, walk in enumerate(best.walks)]
    covered = np.unique(np.concatenate(seen))
    for T in r.cuts:
        assert np.isin(T, covered).sum() <= 1 + sum(int(cut_value(s, np.array([T]))[0]) for s in seen)


@pytest.mark.slow
def test_cuts_tighten_a_fractional_master_and_stay_a_bound():
    """Two aircraft on a dense map, K = 6: the master without cuts is fractional; the cuts move its bound down and
    never below the optimum (bnb's team search, exact)."""
    team = build_team(dense_instance(0), [Platform(), Platform()], 6, dilated=False)
    opt = solve(team, "bnb").objective
    scale = float(team.weights.sum())
    r = team_cut_bound(team, rounds=1)
    assert r.bound >= opt - 1e-9 * scale
    assert r.bound <= r.without_cuts + 1e-9 * scale
    assert r.value <= opt + 1e-12 * scale
    for rec in r.rounds:
        assert rec["cuts"] > 0 and rec["bound"] >= opt - 1e-9 * scale
    assert r.rounds and r.cuts and all(len(set(T)) == 3 for T in r.cuts)
    assert r.bound < r.without_cuts                                  # this master is fractional: the cuts bite
    # stopped anywhere (in the master without cuts, or pricing under them), it is still a bound
    for limit in (0.3, 1.5):
        short = team_cut_bound(team, rounds=1, time_limit=limit)
        assert short.bound >= opt - 1e-9 * scale


def test_separation_finds_the_odd_cycle_of_half_walks():
    """Two aircraft, walks ``{e0, e1}``, ``{e1, e2}``, ``{e0, e2}`` and ``{e3}`` (unit weights): the master puts 1/2
    on each and covers the triple with 1.5 aircraft (LP 3.5, best plan 3); the triple's cut is violated by 1/2,
    separation returns it, and with it the master is the plan's 3."""
    from uavsearch.native.team_cuts import CutMaster

    m = CutMaster(np.ones(4), [2])
    for key, idx in (("a", [0, 1]), ("b", [1, 2]), ("c", [0, 2]), ("d", [3])):
        m.add(0, key, np.asarray(idx), np.ones(len(idx)))
    value, prices, x = m.solve()
    assert value == pytest.approx(3.5)
    assert separate(m, x) == [(0, 1, 2)]
    m.add_cut((0, 1, 2))
    value, prices, x = m.solve()
    assert value == pytest.approx(3.0)
    assert prices[4] > 0                                   # the cut binds: its dual is the last price
    with pytest.raises(ValueError, match="three distinct"):
        m.add_cut((0, 1, 1))
