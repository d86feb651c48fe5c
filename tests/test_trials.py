"""Sampled targets: the time to detection over many trials, and POS over time against the expected mission."""

from __future__ import annotations

import json

import numpy as np
import pytest

from uavsearch.cli import main
from uavsearch.planning import make_planner, simulate
from uavsearch.planning.trials import run_trials
from uavsearch.scenario import dense_instance, scattered_instance


def test_sampled_pos_converges_to_the_expected_pos():
    sc = scattered_instance(3)
    r = simulate(sc, make_planner("greedy"), steps=30)
    tr = run_trials(sc, r, 4000, seed=1)
    emp, exp = tr.empirical_pos, tr.expected_pos
    se = np.sqrt(np.maximum(exp * (1 - exp), 1e-9) / tr.trials)
    assert np.all(np.abs(emp - exp) <= 4.5 * se + 1e-12), np.max(np.abs(emp - exp) / se)
    assert tr.found.size == int(round(emp[-1] * tr.trials)) and tr.found.min() >= 1 and tr.found.max() <= 30
    again = run_trials(sc, r, 4000, seed=1)
    assert np.array_equal(again.detected_at, tr.detected_at)          # seeded


def test_a_sampled_mission_flies_the_expected_missions_waypoints_until_detection():
    sc = dense_instance(0)
    planner = make_planner("greedy")
    full = simulate(sc, planner, steps=25)
    for seed in range(6):
        s = simulate(sc, make_planner("greedy"), steps=25, mode="sampled", seed=seed)
        assert s.positions == full.positions[:len(s.positions)]


def test_every_stage_of_the_bilp_mission_is_at_least_as_good_as_greedy():
    sc = scattered_instance(3)
    planner = make_planner("bilp", K=6)
    simulate(sc, planner, steps=24)
    assert planner.log and all(st["greedy_objective"] is not None for st in planner.log)
    for st in planner.log:
        assert st["objective"] >= st["greedy_objective"] - 1e-12, st


def test_cli_trials_table_json_plot_and_bad_input(tmp_path, capsys):
    png = tmp_path / "trials.png"
    base = ["simulate", "--instance", "scattered", "--seed", "3", "-K", "5", "--steps", "20", "--mode", "sampled"]
    assert main(base + ["--trials", "300", "--compare", "greedy", "--trials-plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "| bilp |" in out and "| greedy |" in out and png.stat().st_size > 20_000
    assert main(base + ["--trials", "200", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["trials"] == 200 and 0 <= rows[0]["pos"] <= 1 and rows[0]["pos_95ci"][0] <= rows[0]["pos"]
    assert main(base[:-2] + ["--trials", "10"]) == 2                    # needs --mode sampled
    assert main(base + ["--trials", "0"]) == 2
    assert main(base + ["--trials-plot", str(png)]) == 2                 # needs --trials
    err = capsys.readouterr().err
    assert "trials" in err


@pytest.mark.parametrize("trials", [1, 7])
def test_few_trials_still_report(trials):
    sc = scattered_instance(1)
    r = simulate(sc, make_planner("greedy"), steps=5)
    s = run_trials(sc, r, trials).summary()
    assert s["trials"] == trials and 0 <= s["detected"] <= trials
