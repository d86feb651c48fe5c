"""Target motion from particles: eq. (1) is the case of one particle per cell, and files load as OpenDrift writes them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from uavsearch.cli import main
from uavsearch.errors import InputError
from uavsearch.problem import build_problem
from uavsearch.scenario import Scenario, dense_instance, load_scenario, scattered_instance
from uavsearch.scenario.particles import ParticleCloud, from_drift, read_particles
from uavsearch.solvers import solve
from uavsearch.solvers.enumeration import enumerate_optimum

DATA = Path(__file__).parent / "data"


def _as_particles(sc, K):
    cloud = from_drift(sc.prior, sc.drift.dx, sc.drift.dy, sc.cell_size, K + 1)
    return Scenario.from_particles(cloud, sc.shape, sc.cell_size, drift=sc.drift, sensor=sc.sensor,
                                   platform=sc.platform, name=sc.name + "-particles")


@pytest.mark.parametrize("make,K", [(lambda: dense_instance(0), 6), (lambda: scattered_instance(3), 6),
                                    (lambda: scattered_instance(1), 8)])
def test_one_particle_per_cell_is_the_drift_of_eq_1(make, K):
    sc = make()
    grid = build_problem(sc, K, dilated=False)
    part = build_problem(_as_particles(sc, K), K, dilated=False)
    assert np.array_equal(grid.nodes, part.nodes)                       # the same reduced graph
    assert np.allclose(grid.elements.weights, part.elements.weights)   # the same elements, in the same order
    for Lg, Lp in zip(grid.elements.location, part.elements.location):
        assert (Lg != Lp).nnz == 0                                       # the same location matrices
    a, b = solve(grid, "bnb"), solve(part, "bnb")
    assert a.status.value == b.status.value == "optimal"
    assert b.objective == pytest.approx(a.objective, rel=1e-12)


def test_particle_model_equals_enumeration_and_every_backend():
    rng = np.random.default_rng(3)
    T, P = 6, 120
    x0, y0 = rng.uniform(4, 16, P), rng.uniform(4, 12, P)
    vx, vy = rng.normal(0.6, 0.3, P), rng.normal(0.2, 0.3, P)
    t = np.arange(T)[:, None]
    x, y = x0 + vx * t, y0 + vy * t
    x[3:, :5] = np.nan                                                   # five particles stranded at step 3
    cloud = ParticleCloud(x, y, rng.dirichlet(np.ones(P)) * 0.9)
    sc = Scenario.from_particles(cloud, (16, 20), 1.0, name="cloud")
    p = build_problem(sc, 5, tau=0.0)
    assert p.elements.num_elements < P                                   # particles seen alike were grouped
    best, _, _ = enumerate_optimum(p)
    for backend in ("bnb", "highs"):
        r = solve(p, backend)
        assert r.status.value == "optimal" and r.objective == pytest.approx(best, abs=1e-9)
    r = solve(p, "highs", "flow")
    assert r.objective == pytest.approx(best, abs=1e-9)


def test_the_shipped_files_are_what_the_script_makes_and_agree(tmp_path):
    pytest.importorskip("xarray")
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_particles", DATA / "make_particles.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.write(tmp_path)
    sc = load_scenario(DATA / "particles-instance.json")
    assert sc.particles.size == mod.PARTICLES and sc.particles.steps == mod.STEPS
    fresh = read_particles(tmp_path / "particles.csv", sc.geo)
    assert np.array_equal(fresh.x, sc.particles.x, equal_nan=True)      # the committed CSV is the script's
    nc = read_particles(DATA / "particles.nc", sc.geo)                   # OpenDrift's layout, float32 lon/lat
    err_m = np.nanmax(np.hypot(nc.x - sc.particles.x, nc.y - sc.particles.y)) * sc.geo.metres_per_unit
    assert err_m < 1.0
    assert sc.prior.sum() == pytest.approx(1.0) and sc.map_at(20).sum() <= 1.0 + 1e-9


def test_plan_a_raft_search_from_the_particle_file(tmp_path, capsys):
    out = tmp_path / "raft.geojson"
    assert main(["plan", "--instance", str(DATA / "particles-instance.json"), "-K", "8", "--export", str(out)]) == 0
    text = capsys.readouterr().out
    assert "54.1" in text and "7.8" in text and "bearing" in text
    fc = json.loads(out.read_text())
    assert len([f for f in fc["features"] if f["geometry"]["type"] == "Point"]) == 8
    assert main(["plan", "--instance", str(DATA / "particles-instance.json"), "-K", "8", "--particles",
                 str(DATA / "particles.nc"), "--export", str(tmp_path / "raft.kml")]) == 0


@pytest.mark.parametrize("content,field", [
    ("particle,time,x,y,weight\n0,0,1,1,0.7\n1,0,2,2,0.7\n", "particles.weight"),
    ("particle,time,x,y\n0,0.5,1,1\n", "particles.time"),
    ("particle,time,x,y\n0,0,one,1\n", "particles"),
    ("particle,t,x,y\n0,0,1,1\n", "particles"),
    ("particle,time,x,y,weight\n0,0,1,1,0.2\n0,1,1,1,0.3\n", "particles.weight"),
    ("particle,time,lat,lon\n0,0,54,7\n", "particles"),
])
def test_bad_particle_files_are_exit_2_naming_the_field(tmp_path, capsys, content, field):
    f = tmp_path / "p.csv"
    f.write_text(content)
    assert main(["solve", "--instance", "scattered", "-K", "3", "--particles", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"uavsearch: error: {field}=")


def test_a_horizon_beyond_the_particle_data_is_refused():
    sc = load_scenario(DATA / "particles-instance.json")
    with pytest.raises(InputError, match="particle data cover steps"):
        build_problem(sc, 45)


@pytest.mark.parametrize("planner", ["greedy", "bilp"])
def test_a_mission_on_one_particle_per_cell_flies_as_on_the_map(planner):
    from uavsearch.planning import make_planner, simulate

    sc = scattered_instance(3)
    steps, K = 16, 4
    part = Scenario.from_particles(from_drift(sc.prior, sc.drift.dx, sc.drift.dy, sc.cell_size, steps + K + 2),
                                   sc.shape, sc.cell_size, drift=sc.drift, sensor=sc.sensor, platform=sc.platform)
    a = simulate(sc, make_planner(planner, K=K), steps)
    b = simulate(part, make_planner(planner, K=K), steps)
    assert b.positions == a.positions
    assert np.allclose(b.p_detect, a.p_detect, rtol=1e-12, atol=1e-15)


def test_a_particle_mission_and_its_trials(capsys):
    from uavsearch.planning import make_planner, simulate
    from uavsearch.planning.trials import run_trials

    sc = load_scenario(DATA / "particles-instance.json")
    r = simulate(sc, make_planner("greedy"), steps=30, keep_maps=True)
    assert 0 < r.pod <= sc.particles.weight.sum() + 1e-12
    assert r.maps[-1].sum() <= sc.particles.weight.sum() - r.pod + 1e-9        # what is left, inside the area
    tr = run_trials(sc, r, 3000, seed=2)
    se = np.sqrt(max(r.pod * (1 - r.pod), 1e-9) / 3000)
    assert abs(tr.empirical_pos[-1] - r.pod) < 4.5 * se
    s = simulate(sc, make_planner("greedy"), steps=30, mode="sampled", seed=1)
    assert s.positions == r.positions[:len(s.positions)]
    assert main(["simulate", "--instance", str(DATA / "particles-instance.json"), "-K", "5", "--steps", "10"]) == 0


def test_a_time_varying_drift_sequence(tmp_path):
    from uavsearch.scenario import save_scenario

    sc = scattered_instance(3)
    path = save_scenario(sc, tmp_path / "s.json")
    data = json.loads(path.read_text())
    data["drift"] = {"sequence": [[1, 0]] * 7}                          # the same as the constant drift (1, 0)
    path.write_text(json.dumps(data))
    seq = load_scenario(path)
    a, b = solve(build_problem(sc, 6), "bnb"), solve(build_problem(seq, 6), "bnb")
    assert b.objective == pytest.approx(a.objective, rel=1e-12)
    data["drift"] = {"sequence": [[1, 0], [1, 0], [0, 1], [0, 1], [-1, 0], [0, 0], [0, 0]]}   # the current turns
    path.write_text(json.dumps(data))
    turned = load_scenario(path)
    m3 = turned.map_at(3)                                               # moved (+2, +1) cells after three steps
    expect = np.zeros_like(sc.prior)
    expect[1:, 2:] = sc.prior[:-1, :-2]
    assert np.allclose(m3, expect)
    p = build_problem(turned, 5, tau=0.0)
    best, _, _ = enumerate_optimum(p)
    assert solve(p, "bnb").objective == pytest.approx(best, abs=1e-12)
    with pytest.raises(InputError, match="particle data cover"):
        build_problem(turned, 8)
    data["drift"] = {"sequence": [[0.5, 0]]}
    path.write_text(json.dumps(data))
    assert main(["solve", "--instance", str(path), "-K", "1"]) == 2
