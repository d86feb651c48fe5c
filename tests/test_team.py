"""Teams of aircraft: the joint model on every MILP backend equals exhaustive enumeration of walk combinations."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cases import CASES
from conftest import MILP_BACKENDS

from uavsearch.cli import main
from uavsearch.errors import InputError
from uavsearch.models.team import TEAM_FORMULATIONS, build_team_spec
from uavsearch.problem import FreeStart, Relocation
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, scattered_instance
from uavsearch.solvers import solve

def _pick(kind, map_kind, start):
    return next(c for c in CASES if c.kind == kind and map_kind in c.id and c.start == start and "scaled" not in c.id)


#: fixed and rotary wing, dense and scattered maps, free start and a start state
TEAM_CASES = [_pick("fixed-wing", "scattered", "free"), _pick("fixed-wing", "dense", "free"),
              _pick("rotary-wing", "dense", "free"), _pick("rotary-wing", "scattered", "state")]


def _team(case, n=2, K=3, separation=True):
    sc = case.problem().scenario
    return build_team(sc, [sc.platform] * n, K, separation=separation)


@pytest.fixture(scope="module")
def oracle():
    cache = {}

    def get(key, team):
        if key not in cache:
            cache[key] = solve(team, "enumerate")
        return cache[key]

    return get


def _params():
    out = []
    for c in TEAM_CASES:
        for b in MILP_BACKENDS:
            for f in ("paper-corrected", "flow"):
                quick = b == "highs" and c is TEAM_CASES[0]
                out.append(pytest.param(c, b, f, id=f"{c.id}-{b}-{f}", marks=() if quick else pytest.mark.slow))
    return out


@pytest.mark.parametrize("case,backend,formulation", _params())
def test_team_of_two_equals_enumeration(case, backend, formulation, oracle):
    team = _team(case)
    best = oracle(case.id, team)
    r = solve(team, backend, formulation)
    assert r.status.value == "optimal", r.message
    assert r.objective == pytest.approx(best.objective, rel=1e-6, abs=1e-9)
    assert team.check(r.walks) == [] and r.bound >= r.objective - 1e-9


def test_team_of_three_on_a_tiny_case():
    case = next(c for c in CASES if c.kind == "rotary-wing" and c.start == "free")
    sc = case.problem().scenario
    team = build_team(sc, [sc.platform] * 3, 2, tau=0.0)
    best = solve(team, "enumerate")
    for form in ("paper-corrected", "flow"):
        r = solve(team, "highs", form)
        assert r.objective == pytest.approx(best.objective, abs=1e-9) and team.check(r.walks) == []


@pytest.mark.slow                      # 5 s; quick-suite budget (the team-of-two enumeration cases stay quick)
def test_each_element_counts_once_and_separation_binds():
    sc = scattered_instance(3)
    on = build_team(sc, [Platform(), Platform()], 3)
    off = build_team(sc, [Platform(), Platform()], 3, separation=False)
    r_on, r_off = solve(on, "highs"), solve(off, "highs")
    assert r_off.objective >= r_on.objective - 1e-12
    # the same walk twice adds nothing: each element counts once
    from uavsearch.problem import walk_objective

    w = r_on.walks[0]
    assert off.objective([w, w]) == pytest.approx(walk_objective(on.members[0], w))
    assert on.check([w, w]) and "separation" in on.check([w, w])[0]
    spec = build_team_spec(on, "flow")
    assert any(f.name == "separation" for f in spec.families)
    assert not any(f.name == "separation" for f in build_team_spec(off, "flow").families)


def test_sequential_is_feasible_and_no_better_than_the_joint_optimum():
    sc = scattered_instance(3)
    team = build_team(sc, [Platform(), Platform()], 3, starts=[FreeStart(), Relocation(2.0, 2.0)])
    seq = solve(team, "sequential")
    joint = solve(team, "highs", "flow")
    assert seq.status.value == "feasible" and team.check(seq.walks) == []
    assert seq.objective <= joint.objective + 1e-12
    assert seq.objective == pytest.approx(team.objective(seq.walks))
    assert joint.extra["mip_start"] == "sequential" and joint.extra["warm_start_used"]


def test_team_formulations_and_refusals():
    sc = scattered_instance(1)
    team = build_team(sc, [Platform(), Platform(kind="rotary-wing", speed=4.0)], 3)
    for form in TEAM_FORMULATIONS:
        s = build_team_spec(team, form)
        assert s.families[-1].name in ("coverage", "separation")
    with pytest.raises(InputError, match="no team version"):
        build_team_spec(team, "flow-fixed")
    with pytest.raises(InputError, match="solver"):
        solve(team, "no-such-solver")
    with pytest.raises(InputError, match="1 to"):
        build_team(sc, [], 3)


def test_cli_team(tmp_path, capsys):
    f = tmp_path / "team.json"
    f.write_text(json.dumps({"aircraft": [{"kind": "fixed-wing"}, {"kind": "rotary-wing", "start": "30,10"}]}))
    assert main(["solve", "--instance", "scattered", "--seed", "3", "-K", "3", "--team", str(f),
                 "--solver", "highs,sequential"]) == 0
    out = capsys.readouterr().out
    assert "aircraft 1" in out and "aircraft 2" in out and "sequential" in out
    assert main(["solve", "--instance", "scattered", "--seed", "3", "-K", "3", "--aircraft", "2", "--solver", "highs",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["results"][0]["walks"]) == 2
    f.write_text(json.dumps({"aircraft": [{"kind": "jet"}]}))
    assert main(["solve", "--instance", "scattered", "-K", "3", "--team", str(f)]) == 2
    assert main(["solve", "--instance", "scattered", "-K", "3", "--aircraft", "0"]) == 2


def test_cli_team_plot_and_one_mission_file_per_aircraft(tmp_path, capsys):
    from uavsearch.field.missionfile import read_mission

    png, plan = tmp_path / "team.png", tmp_path / "team.plan"
    assert main(["solve", "--instance", "scattered", "--seed", "3", "-K", "4", "--aircraft", "2", "--solver",
                 "sequential", "--plot", str(png), "--origin", "54.2,-10.4", "--cell-size-m", "40",
                 "--export", str(plan)]) == 0
    assert png.stat().st_size > 20_000
    for j in (1, 2):
        assert len(read_mission(tmp_path / f"team-a{j}.plan")) == 4
    # a bad HTML path is refused before any solve
    assert main(["solve", "--instance", "scattered", "-K", "3", "--aircraft", "2", "--html", str(tmp_path / "m.txt")]) == 2


def test_one_solve_and_one_result_for_one_aircraft_and_for_a_team():
    """A single aircraft is a team of one: ``solve`` takes either, and returns one result type."""
    from uavsearch.errors import InputError
    from uavsearch.problem import build_problem
    from uavsearch.scenario import Platform, scattered_instance
    from uavsearch.solvers import SolveResult, solve
    from uavsearch.solvers.result import Termination

    sc = scattered_instance(1)
    team = build_team(sc, [Platform(), Platform()], 3)
    joint = solve(team, "bnb")
    assert isinstance(joint, SolveResult) and joint.aircraft == 2 and joint.walk is None
    d = joint.to_dict()
    assert len(d["walks"]) == 2 and "walk" not in d and d["termination"] == "optimal"
    seq = solve(team, "sequential")
    assert seq.termination == Termination.HEURISTIC and seq.primal.value == "solver_incumbent"
    one = solve(build_problem(sc, 3), "bnb")
    assert one.walks == [one.walk] and one.aircraft == 1
    d1 = one.to_dict()
    assert d1["walk"] == d1["walks"][0]
    for bad in (None, "problem", 3):
        with pytest.raises(InputError, match="^problem="):
            solve(bad)
    with pytest.raises(InputError, match="^options="):
        solve(build_problem(sc, 3), options={"time_limit": 5})


def test_team_capability_is_declared_in_the_registry_and_sequential_is_a_registered_heuristic():
    """Which backends plan teams is the registry's word (``teams``), not a string test; ``sequential`` is a registered
    heuristic: on a team of one it flies bnb's walk and still never claims a proof."""
    from uavsearch.errors import InputError
    from uavsearch.problem import build_problem
    from uavsearch.problem.team import team_of
    from uavsearch.scenario import Platform, scattered_instance
    from uavsearch.solvers import available_backends, backend_names, get_backend_class, solve
    from uavsearch.solvers.result import Termination

    assert "sequential" in backend_names() and "sequential" not in available_backends()
    assert get_backend_class("sequential").heuristic and get_backend_class("bnb").teams
    sc = scattered_instance(1)
    p = build_problem(sc, 4)
    exact, heur = solve(p, "bnb"), solve(p, "sequential")
    assert heur.status.value == "feasible" and heur.termination == Termination.HEURISTIC and heur.bound is None
    assert heur.objective == pytest.approx(exact.objective, abs=1e-12) and heur.walks == [heur.walk]
    # the team of one is the problem itself: same elements, same optimum
    one = team_of([p])
    assert solve(one, "bnb").objective == pytest.approx(exact.objective, abs=1e-12)
    assert solve(one, "enumerate").objective == pytest.approx(exact.objective, abs=1e-12)
    team = build_team(sc, [Platform(), Platform()], 3)
    with pytest.raises(InputError, match="team search takes no solver options"):
        solve(team, "bnb", options=__import__("uavsearch.solvers", fromlist=["SolveOptions"]).SolveOptions(
            solver_options={"beam_width": 0}))


@pytest.mark.parametrize("formulation", ["paper-corrected", pytest.param("flow", marks=pytest.mark.slow)])
def test_a_team_of_one_has_the_single_aircrafts_model_and_optimum(formulation):
    """For one aircraft the team's spec is exactly the single spec (columns, rows, names), and every route agrees."""
    from uavsearch.models import build_spec
    from uavsearch.models.team import build_team_spec
    from uavsearch.problem import build_problem
    from uavsearch.problem.team import team_of
    from uavsearch.scenario import scattered_instance

    p = build_problem(scattered_instance(2), 3)
    single, one = build_spec(p, formulation), build_team_spec(team_of([p]), formulation)
    assert one.column_names() == single.column_names() and one.row_names() == single.row_names()
    assert (one.A != single.A).nnz == 0 and np.array_equal(one.objective, single.objective)
    r1, r2 = solve(p, "highs", formulation), solve(team_of([p]), "highs", formulation)
    assert r2.status.value == "optimal" and r2.objective == pytest.approx(r1.objective, abs=1e-12)
    assert r2.walks[0].nodes == r2.walk.nodes and len(r2.walks) == 1
    b1, b2 = solve(p, "bnb", formulation), solve(team_of([p]), "bnb", formulation)      # the single search itself
    assert (b2.objective, b2.nodes, b2.walk.nodes) == (b1.objective, b1.nodes, b1.walk.nodes)


def test_team_options_a_team_cannot_use_are_refused_not_ignored(capsys):
    """--without, --warm-start and --start have no meaning for a team's solve (and --start for a team's mission):
    each is refused in one line naming the option, exit 2, before any solve."""
    base = ["--instance", "scattered", "-K", "3", "--aircraft", "2"]
    for argv, field in ((["solve", *base, "--solver", "highs", "--without", "coverage"], "without"),
                        (["solve", *base, "--warm-start"], "warm_start"),
                        (["solve", *base, "--start", "10,10"], "start"),
                        (["simulate", *base, "--steps", "4", "--start", "10,10"], "start")):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"uavsearch: error: {field}="), (argv, err)
