"""The iterative framework against hand-computable cases (Sect. 4, eqs. 1, 4-5, 7)."""

import json

import numpy as np
import pytest

from uavsearch.cli import main
from uavsearch.graphs import hex_lattice
from uavsearch.planning import APFPlanner, BILPPlanner, make_planner, simulate
from uavsearch.graphs.lattice import heading_between
from uavsearch.planning.state import detection_map
from uavsearch.scenario import Drift, Platform, Scenario, Sensor, dense_instance, scattered_instance

ALWAYS = Sensor(W=1e6, eta=0.5)   # pg = 1 - exp(-1e6 / d): detects for sure inside its range


def _one_cell(ix=9, iy=8, drift=(0, 0), shape=(16, 20), sensor=ALWAYS, kind="fixed-wing"):
    prior = np.zeros(shape)
    prior[iy, ix] = 1.0
    return Scenario(prior=prior, drift=Drift(*drift), sensor=sensor, platform=Platform(kind=kind))


def _eq7(scenario, result, sensor_range=None):
    """Sum over steps of sum_c pc_k(c) pg_k(o_k, c) with pc updated by eq. 4 (B = 1), recomputed here."""
    pc = np.array(scenario.prior, dtype=float)
    total = 0.0
    for pos in result.positions:
        pc = scenario.drift.advance(pc, 1)
        if pos is None:
            continue
        pg = detection_map(scenario, pos, sensor_range)
        total += float((pc * pg).sum())
        pc = pc * (1 - pg)
    return total


@pytest.mark.parametrize("planner", ["bilp", "apf", "greedy"])
def test_one_cell_map_with_a_sensor_that_always_detects(planner):
    sc = _one_cell(sensor=Sensor.from_fov_radius(2.5, eta=1 - 1e-12))
    r = simulate(sc, make_planner(planner, K=4), steps=8)
    assert r.pod == pytest.approx(1.0, abs=1e-6)          # all mass found
    first = next(i for i, p in enumerate(r.p_detect) if p > 0)
    assert r.p_detect[first] == pytest.approx(1.0, abs=1e-6) and r.p_detect[first + 1:].sum() == pytest.approx(0, abs=1e-6)


def test_a_target_that_leaves_the_grid_is_never_detected():
    sc = _one_cell(ix=19, drift=(1, 0))   # easternmost column, drifting east: gone before the first look
    for planner in ("apf", "greedy", "sweep"):
        assert simulate(sc, make_planner(planner, K=4), steps=6).pod == 0.0


def test_one_step_is_eqs_1_4_and_5():
    sc = scattered_instance(1)
    r = simulate(sc, APFPlanner(), steps=1, keep_maps=True)
    pg = detection_map(sc, r.positions[0])
    expect = sc.drift.advance(sc.prior, 1) * (1 - pg)      # eq. 4 with B = 1
    assert np.allclose(r.maps[0], expect)
    normalised = expect / expect.sum()                      # eq. 5
    assert normalised.sum() == pytest.approx(1.0)
    assert r.pod == pytest.approx(1 - expect.sum() - (sc.prior.sum() - sc.drift.advance(sc.prior, 1).sum()))


@pytest.mark.parametrize("planner", ["bilp", "apf", "greedy", "sweep", "square"])
@pytest.mark.parametrize("kind", ["fixed-wing", "rotary-wing"])
def test_expected_pod_is_the_sum_of_eq_7_and_the_path_is_flyable(planner, kind):
    sc = dense_instance(3, platform=Platform(kind=kind))
    r = simulate(sc, make_planner(planner, K=5), steps=24)
    assert r.pod == pytest.approx(_eq7(sc, r), rel=1e-12)
    assert np.all(r.p_detect >= 0) and r.pod <= 1.0
    lat = hex_lattice(*sc.extent, sc.platform.spacing)
    ids = [lat.nearest(*p)[0] if p is not None else None for p in r.positions]
    prev = None
    for a, b in zip(ids, ids[1:]):
        if a is None or b is None:          # relocation in between
            prev = None
            continue
        h = heading_between(lat, a, b)
        if kind == "rotary-wing":
            assert h is not None or a == b
        else:
            assert h is not None, "a fixed wing moved to a non-neighbour or hovered"
            if prev is not None:
                assert (h - prev) % 6 in (0, 1, 5), "a fixed wing turned more than 60 degrees"
        prev = h


def test_bilp_planner_beats_or_matches_apf_on_a_dense_instance():
    sc = dense_instance(0)
    bilp = simulate(sc, BILPPlanner(8), steps=40)
    apf = simulate(sc, APFPlanner(), steps=40)
    assert bilp.pod > apf.pod
    assert all(g["status"] == "optimal" for g in bilp.stage_log)


def test_sampled_mode_stops_at_detection():
    sc = _one_cell(sensor=Sensor.from_fov_radius(2.5, eta=1 - 1e-12))
    r = simulate(sc, make_planner("apf"), steps=20, mode="sampled", seed=1)
    assert r.detected_at is not None and r.steps == r.detected_at
    assert r.target_cells[-1] == (8, 9)


def test_bad_mission_inputs():
    from uavsearch.errors import InputError

    with pytest.raises(InputError, match="steps"):
        simulate(scattered_instance(0), APFPlanner(), steps=0)
    with pytest.raises(InputError, match="mode"):
        simulate(scattered_instance(0), APFPlanner(), steps=3, mode="guess")
    with pytest.raises(InputError, match="planner"):
        make_planner("magic")


def test_experiment_resumes(tmp_path):
    from uavsearch.planning.experiment import run_experiment, summary_table

    out = tmp_path / "exp.json"
    rows = run_experiment(out, ("scattered",), (4,), range(2), steps=12, progress=False)
    assert len(rows) == 2 and json.loads(out.read_text())["runs"] == rows
    again = run_experiment(out, ("scattered",), (4,), range(3), steps=12, progress=False)
    assert again[:2] == rows and len(again) == 3
    assert "| scattered | 4 | 3 |" in summary_table(again)


@pytest.mark.slow
def test_simulate_cli_writes_pictures(tmp_path, capsys):
    png, gif, pod = tmp_path / "m.png", tmp_path / "m.gif", tmp_path / "pod.png"
    code = main(["simulate", "--instance", "scattered", "--seed", "2", "-K", "4", "--steps", "12", "--plot", str(png),
                 "--gif", str(gif), "--compare", "apf,greedy", "--pod-plot", str(pod)])
    assert code == 0
    out = capsys.readouterr().out
    assert "bilp" in out and "apf" in out
    for f in (png, gif, pod):
        assert f.stat().st_size > 1000
    assert main(["simulate", "--instance", "scattered", "--steps", "0"]) == 2
    assert main(["simulate", "--instance", "scattered", "--planner", "magic", "--steps", "3"]) == 2


def test_mission_through_relocation_and_an_emptied_map():
    """Regression: after a relocation the last two waypoints are not neighbours (this mission crashed)."""
    sc = scattered_instance(2)          # 36 cells wide: all mass drifts off the grid by about step 36
    planner = BILPPlanner(8, dilated=False)   # the paper's reduced graph: walks end at its border, forcing relocation
    r = simulate(sc, planner, steps=60)
    assert r.steps == 60
    assert any(g["relocated"] for g in planner.log)
    assert r.pod == pytest.approx(_eq7(sc, r), rel=1e-12)
    assert sum(r.p_detect[40:]) == 0.0  # nothing left to find once the mass has left the area
