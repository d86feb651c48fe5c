"""A team's receding-horizon mission, its baselines, the CLI and the resumable team experiment."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from uavsearch.cli import main
from uavsearch.planning.team_experiment import run_team_experiment, summary_table
from uavsearch.planning import IndependentPlanner, JointPlanner, SplitPatternPlanner, simulate
from uavsearch.scenario import Platform, generate


@pytest.fixture(scope="module")
def joint_run():
    sc = generate("scattered", 2)
    return sc, simulate(sc, JointPlanner(4), 16, platforms=[sc.platform] * 2)


def test_joint_mission_flies_feasible_separated_walks(joint_run):
    sc, r = joint_run
    assert r.steps == 16 and len(r.p_detect) == 16 and r.fallbacks == 0
    assert r.pod == pytest.approx(float(np.sum(r.p_detect))) and 0 < r.pod < 1
    spacing = sc.platform.spacing
    for j in range(2):
        pts = [p for p in r.tracks[j] if p is not None]
        assert len(pts) >= 12
        # consecutive waypoints one lattice step apart (fixed wing: never hovering)
        steps = [math.dist(a, b) for a, b in zip(r.tracks[j], r.tracks[j][1:]) if a is not None and b is not None]
        assert steps and max(abs(d - spacing) for d in steps) < 1e-9
    both = [(a, b) for a, b in zip(*r.tracks) if a is not None and b is not None]
    assert all(a != b for a, b in both)                       # separation: never one node at one step
    for g in r.stage_log:                                      # each joint stage at least the sequential plan
        assert g["status"] == "optimal" and g["objective"] >= g["sequential_objective"] - 1e-12


def test_joint_beats_independent_and_split_tracks_split_the_box(joint_run):
    sc, joint = joint_run
    ind = simulate(sc, IndependentPlanner(4, 2), 16, platforms=[sc.platform] * 2)
    assert joint.pod >= ind.pod - 1e-9
    split = simulate(sc, SplitPatternPlanner(2), 40, platforms=[sc.platform] * 2)
    ys = [np.mean([p[1] for p in pos if p is not None]) for pos in split.tracks]
    assert ys[0] < ys[1]                                       # aircraft 1 sweeps the lower strip


def test_sampled_team_mission_stops_at_detection():
    sc = generate("dense", 1)
    r = simulate(sc, JointPlanner(3, solver="sequential"), 30, mode="sampled", seed=4, platforms=[sc.platform] * 2)
    assert r.detected_at is None or r.steps == r.detected_at


def test_mixed_team_mission():
    sc = generate("scattered", 0)
    r = simulate(sc, JointPlanner(3), 8, platforms=[Platform(), Platform(kind="rotary-wing")])
    assert r.steps == 8 and r.pod > 0


def test_cli_team_mission(capsys, tmp_path):
    pod = tmp_path / "pod.png"
    assert main(["simulate", "--instance", "scattered", "--seed", "2", "-K", "3", "--steps", "8", "--aircraft", "2",
                 "--compare", "sequential,independent,parallel", "--pod-plot", str(pod)]) == 0
    out = capsys.readouterr().out
    for name in ("joint", "sequential", "independent", "parallel-split"):
        assert name in out
    assert pod.stat().st_size > 10_000
    assert main(["simulate", "--instance", "scattered", "-K", "3", "--steps", "4", "--platform", "fixed-wing:4",
                 "--platform", "rotary-wing:4", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data[0]["positions"]) == 2
    for bad in (["--aircraft", "2", "--gif", str(tmp_path / "x.gif")], ["--aircraft", "2", "--plot", str(tmp_path / "x.txt")],
                ["--aircraft", "2", "--platform", "fixed-wing", "--platform", "fixed-wing"],
                ["--platform", "jet:4"], ["--platform", "fixed-wing:fast", "--platform", "fixed-wing"],
                ["--aircraft", "2", "--planner", "apf"]):
        assert main(["simulate", "--instance", "scattered", "-K", "3", "--steps", "4", *bad]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("uavsearch: error:")


def test_team_experiment_resumes_without_duplicates(tmp_path):
    out = tmp_path / "team.json"
    kw = dict(instances=("scattered",), Ks=(3,), seeds=range(2), steps=6, seconds_per_step=1.0, progress=False)
    rows = run_team_experiment(out, **{**kw, "seeds": range(1)})
    assert len(rows) == 1
    rows = run_team_experiment(out, **kw)
    assert len(rows) == 2 and len(json.loads(out.read_text())["runs"]) == 2
    r = rows[0]
    assert r["pod_joint"] >= r["pod_sequential"] - 0.05 and r["joint_stages_optimal"] == r["joint_stages"]
    table = summary_table(rows)
    assert "| scattered | 3 | 2 |" in table


def test_a_stage_without_a_separated_plan():
    """Two fixed wings at the map's top edge whose only way on is one node: infeasible with separation for
    every solver (found in the team experiment, scattered-4, K = 8); the mission plans that stage without it."""
    from uavsearch.problem import StartState
    from uavsearch.problem.team import build_team
    from uavsearch.solvers import solve

    sc = generate("scattered", 4)
    st = [StartState(28.0, 27.856406460551018, 60.0), StartState(34.0, 24.392304845413264, 60.0)]
    team = build_team(sc, [sc.platform] * 2, 3, st)
    for solver in ("bnb", "highs", "enumerate"):
        assert solve(team, solver).status.value == "infeasible"
    seq = solve(team, "sequential")
    assert seq.status.value == "no_solution" and "keeps clear" in seq.message
    assert solve(build_team(sc, [sc.platform] * 2, 3, st, separation=False), "bnb").status.value == "optimal"
    # the mission's stage from there (each aircraft's last two waypoints give these start states): planned
    # without separation, and logged so, by the joint planner and the sequential one
    from uavsearch.graphs import hex_lattice
    from uavsearch.planning.bilp import stage_start
    from uavsearch.planning.state import MissionState

    lat = hex_lattice(*sc.extent, sc.platform.spacing)
    states = []
    for s in st:
        cur = int(np.argmin((lat.x - s.x) ** 2 + (lat.y - s.y) ** 2))
        h = round(s.heading_deg / 60) % 6
        states.append(MissionState(sc, lat, 5, prev=int(lat.neighbours()[cur][(h + 3) % 6]), cur=cur))
        got = stage_start(states[-1])
        assert (got.x, got.y, got.heading_deg) == pytest.approx((s.x, s.y, s.heading_deg))
    for solver in ("bnb", "sequential"):
        planner = JointPlanner(3, solver=solver)
        plans = planner.plan(states, 60)
        (g,) = planner.log
        assert g["separation"] is False and g["status"] in ("optimal", "feasible"), (solver, g)
        assert all(plan and len(plan) == 3 for plan in plans)


def test_cli_team_mission_map_and_one_mission_file_per_aircraft(tmp_path, capsys):
    from uavsearch.field.missionfile import read_mission

    png, plan = tmp_path / "team.png", tmp_path / "team.plan"
    assert main(["simulate", "--instance", "dense", "--seed", "1", "-K", "3", "--steps", "12", "--aircraft", "2",
                 "--plot", str(png), "--export", str(plan), "--origin", "54.18,7.88", "--cell-size-m", "50"]) == 0
    out = capsys.readouterr().out
    assert png.stat().st_size > 30_000 and "team-a1.plan" in out and "team-a2.plan" in out
    tracks = [read_mission(tmp_path / f"team-a{j}.plan") for j in (1, 2)]
    assert all(len(t) == 12 for t in tracks)
    assert all(a[:2] != b[:2] for a, b in zip(*tracks))        # separated: never one point at one step


def test_cli_team_experiment(tmp_path, capsys):
    out, fig = tmp_path / "team.json", tmp_path / "team.png"
    args = ["experiment", "--aircraft", "2", "--instances", "scattered", "-K", "3", "--seeds", "1", "--steps", "5",
            "--seconds-per-step", "1", "-o", str(out), "--figure", str(fig), "--no-progress"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "| scattered | 3 | 1 |" in text and fig.stat().st_size > 20_000
    assert main(args[:2] + ["1"] + args[3:]) == 2
    assert main(args[:-3] + ["--seconds-per-step", "0", "--no-progress"]) == 2


def test_a_team_of_one_flies_the_one_aircraft_mission():
    """One mission loop: a team planner flying one aircraft gives the one-aircraft mission, step for step."""
    from uavsearch.planning import PatternPlanner

    sc = generate("scattered", 1)
    alone = simulate(sc, PatternPlanner("parallel"), 12)
    team = simulate(sc, SplitPatternPlanner(1), 12, platforms=[sc.platform])
    assert team.aircraft == alone.aircraft == 1
    assert team.positions == alone.positions and team.tracks == [alone.positions]
    assert np.array_equal(team.p_detect, alone.p_detect)
