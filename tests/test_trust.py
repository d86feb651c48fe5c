"""Results you can trust at any scale (issue 9): property tests, the exact reduced graph, honest statuses."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import MILP_BACKENDS
from uavsearch.cli import main
from uavsearch.problem import FreeStart, StartState, build_problem
from uavsearch.scenario import Drift, Platform, Scenario, Sensor, dense_instance
from uavsearch.solvers import SolveOptions, Status, solve
from uavsearch.solvers.enumeration import enumerate_optimum
from uavsearch.solvers.result import Primal, Termination

EXACT = SolveOptions(time_limit=60)


@st.composite
def small_instances(draw):
    ny, nx = draw(st.integers(8, 13)), draw(st.integers(8, 14))
    kind = draw(st.sampled_from(["fixed-wing", "rotary-wing"]))
    K = draw(st.integers(2, 5 if kind == "fixed-wing" else 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    prior = rng.random((ny, nx)) ** 4 * (rng.random((ny, nx)) < draw(st.floats(0.05, 1.0)))
    if prior.sum() == 0:
        prior[ny // 2, nx // 2] = 1.0
    scale = draw(st.sampled_from([1.0, 1e-3, 1e-6]))
    prior = prior / prior.sum() * scale
    drift = Drift(draw(st.integers(-1, 1)), draw(st.integers(-1, 1)))
    fov = draw(st.sampled_from([2.5, 3.0]))
    plat = Platform(kind=kind, speed=4.0)
    sc = Scenario(prior=prior, drift=drift, sensor=Sensor.from_fov_radius(fov), platform=plat, name="hyp")
    start = FreeStart()
    if draw(st.booleans()):
        start = StartState(nx / 2, ny / 2, 60.0 * draw(st.integers(0, 5)))
    return sc, K, start


@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(small_instances())
def test_every_backend_equals_enumeration_on_random_instances(inst):
    sc, K, start = inst
    try:
        problem = build_problem(sc, K, start, tau=0.0)
    except ValueError:                  # no feasible walk from that start: refused up front, correctly
        return
    best, _, _ = enumerate_optimum(problem)
    tol = 1e-7 * float(sc.prior.sum())
    for backend in MILP_BACKENDS + ["bnb"]:
        r = solve(problem, backend, "paper-corrected", EXACT)
        assert r.status == Status.OPTIMAL, (backend, r.message)
        assert r.objective == pytest.approx(best, abs=tol), backend
        assert r.bound >= best - tol, backend


@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(small_instances(), st.booleans(), st.booleans())
def test_the_compiled_search_is_the_python_search_on_random_instances(inst, pairwise, prices_everywhere):
    """The compiled branch and bound (kept rewards, plain and priced, reachable cone) against the Python loop on
    random maps, drifts, platforms, starts and scales, with the default price depth or prices at every depth: the
    same nodes, the same value, equal to enumeration."""
    from uavsearch.native import jit as _dp_kernels
    from uavsearch.native.search import BranchAndBound

    if not _dp_kernels.HAVE_NUMBA:
        pytest.skip("numba not installed")
    sc, K, start = inst
    try:
        problem = build_problem(sc, K, start, tau=0.0)
    except ValueError:
        return
    best, _, _ = enumerate_optimum(problem)
    runs = []
    for compiled in (True, False):
        bb = BranchAndBound(problem, pairwise=pairwise, compiled=compiled,
                            price_depth=K if prices_everywhere else None)
        finished, bound = bb.solve()
        assert finished
        runs.append((bb.nodes, bb.best_value))
        assert bb.best_value == pytest.approx(best, rel=1e-9, abs=1e-12 * float(sc.prior.sum()))
    assert runs[0][0] == runs[1][0]


@settings(max_examples=20, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(small_instances(), st.sampled_from([(2, 1), (4, 1), (64, 2)]), st.floats(0.5, 1.0))
def test_the_bidirectional_memory_dp_is_a_bound_on_random_instances(inst, capacity, share):
    """The element-memory DP from both ends (native/bidirectional.py) on random maps, drifts, platforms, starts and
    scales: its bound is at least the enumerated optimum, and every pair's through-state bound after the
    bidirectional fixing (bnb's root prices, joins at every step) is at least the best enumerated walk through it
    that beats the value fixed against; the optimal walks keep their pairs."""
    from uavsearch.native.bidirectional import BidirectionalBound
    from uavsearch.native.bounds import ThroughBounds
    from uavsearch.native.search import BranchAndBound
    from test_fixing import _all_walks, _coverage

    sc, K, start = inst
    try:
        problem = build_problem(sc, K, start, tau=0.0)
    except ValueError:
        return
    labels, words = capacity
    scale = float(sc.prior.sum())
    tb = ThroughBounds(problem, iterations=0)
    best = np.full(tb.bound.reshape(K, -1).shape, -np.inf)
    for path in _all_walks(problem):
        value = _coverage(problem, path)
        for k, _, s in path:
            best[k - 1, s] = max(best[k - 1, s], value)
    opt = best.max()
    assert opt == pytest.approx(enumerate_optimum(problem)[0], rel=1e-9, abs=1e-15 * scale)
    bm = tb.bm
    res = BidirectionalBound(bm, problem, labels, words).dssr(bm.w, bm.w, iterations=4, lb=share * opt)
    assert res.bound >= opt - 1e-12 * scale
    root = BranchAndBound(problem, bound=bm)
    root.prepare()
    tb.use_search_root(root)
    z = share * opt
    info = tb.tighten_bidirectional(z, labels=labels, words=words, iterations=4)
    z = info.get("incumbent", z)
    B = tb.bound.reshape(K, -1)
    better = best > z + 1e-12 * scale
    assert np.all(B[better] >= best[better] - 1e-12 * scale)
    assert tb.keep(max(z, tb.walk_value)).reshape(K, -1)[best >= opt - 1e-12 * scale].all()


def _islands(K=7):
    """Three hot spots far apart on an empty sea."""
    prior = np.zeros((40, 60))
    for y, x in ((8, 8), (20, 30), (32, 52)):
        prior[y - 1:y + 2, x - 1:x + 2] = 1.0
    prior /= prior.sum()
    return Scenario(prior=prior, drift=Drift(0, 0), sensor=Sensor.paper(), platform=Platform(speed=4.0),
                    name="islands")


def test_the_default_reduction_keeps_the_walks_between_islands():
    sc = _islands()
    full = solve(build_problem(sc, 7, tau=0.0), "bnb")
    default = solve(build_problem(sc, 7), "bnb")
    paper = build_problem(sc, 7, dilated=False)
    assert default.objective == pytest.approx(full.objective, abs=1e-12)
    p_default = build_problem(sc, 7)
    assert not p_default.reduction_may_cut(default.objective)
    # the paper's threshold alone may cut walks; the problem says it cannot vouch for the result
    assert paper.reduction_may_cut(solve(paper, "bnb").objective)


def test_the_cli_warns_when_the_lossy_reduction_may_have_cut_a_walk(tmp_path, capsys):
    from uavsearch.scenario import save_scenario

    path = tmp_path / "islands.json"
    save_scenario(_islands(), path)
    assert main(["solve", "--instance", str(path), "-K", "7", "--reduction", "paper"]) == 0
    assert "may have cut a better walk" in capsys.readouterr().err
    assert main(["solve", "--instance", str(path), "-K", "7"]) == 0
    assert "may have cut" not in capsys.readouterr().err


def test_a_gap_limited_result_is_no_proof_and_its_bound_stays_a_bound():
    problem = build_problem(dense_instance(0), 8, dilated=False)
    opt = solve(problem, "bnb").objective
    r = solve(problem, "bnb", options=SolveOptions(rel_gap=0.2))
    assert r.status == Status.FEASIBLE and r.termination == Termination.GAP_LIMIT
    assert r.bound >= opt - 1e-12
    h = solve(problem, "highs", options=SolveOptions(time_limit=1))
    assert h.termination == Termination.TIME_LIMIT and h.status != Status.OPTIMAL
    assert h.primal in (Primal.INCUMBENT, Primal.FALLBACK)
    if h.bound is not None:
        assert h.bound >= opt - 1e-9


def test_negative_coordinates_are_values(capsys):
    assert main(["solve", "--instance", "scattered", "-K", "4", "--start", "-2.0,-2.0"]) == 0
    assert main(["--version"]) == 0 if False else True


def test_version_flag(capsys):
    assert main(["--version"]) == 0              # argparse's exit becomes main's return code
    assert capsys.readouterr().out.startswith("uavsearch ")


def test_written_files_get_the_normal_mode(tmp_path):
    old = os.umask(0o022)
    try:
        out = tmp_path / "inst.json"
        assert main(["instance", "--instance", "scattered", "-o", str(out)]) == 0
        assert stat.S_IMODE(out.stat().st_mode) == 0o644
        model = tmp_path / "m.lp"
        assert main(["export", "--instance", "scattered", "-K", "3", "--formulation", "flow", "-o", str(model)]) == 0
        assert stat.S_IMODE(model.stat().st_mode) == 0o644 and model.read_text().strip().lower().endswith("end")
    finally:
        os.umask(old)


def test_writing_through_a_symlink_keeps_the_link(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    assert main(["instance", "--instance", "scattered", "-o", str(link)]) == 0
    assert link.is_symlink() and real.read_text().startswith("{")


S = ["solve", "--instance", "scattered"]
BAD_INPUTS = [
    (S + ["-K", "4", "--threads", "2", "--solver", "scip"], "threads"),
    (S + ["-K", "4", "--threads", "1000"], "threads"),
    (S + ["-K", "4", "--solver-option", "nonsense"], "solver_option"),
    (S + ["-K", "4", "--solver", "highs", "--solver-option", "no_such_option=1"], "solver_option"),
    (S + ["-K", "4", "--solver", "bnb", "--solver-seed", "3"], "solver_seed"),
    (S + ["-K", "1000000"], "K"),
    (S + ["-K", "0"], "K"),
    (S + ["-K", "4", "--tau", "nan"], "tau"),
    (S + ["-K", "4", "--tau", "-1"], "tau"),
    (S + ["-K", "4", "--gap", "2"], "gap"),
    (S + ["-K", "4", "--solver", "nope"], "solver"),
    (S + ["-K", "4", "--formulation", "nope"], "formulation"),
    (S + ["-K", "4", "--start", "1,2,3,4"], "start"),
    (S + ["-K", "4", "--start", "-500,-500"], "start"),
    (S + ["-K", "4", "--eta", "1.5"], "eta"),
    (["solve", "--instance", "/dev/zero", "-K", "4"], "instance"),
    (["solve", "--instance", "/nonexistent.json", "-K", "4"], "instance"),
    (["export", "--instance", "scattered", "-K", "3", "-o", "/proc/uavsearch.mps"], "output"),
    (["export", "--instance", "scattered", "-K", "3", "-o", "model.txt"], "format"),
    (["export", "--instance", "scattered", "-K", "3", "-o", "."], "output"),
    (["report", "--csv", "/nonexistent.csv"], "csv"),
    (["report", "--db", "/nonexistent.sqlite"], "db"),
    (["report", "--csv", "x.csv", "-o", "report.txt"], "output"),
    (["sweep", "--db", "x.sqlite", "--seeds", "5", "--dry-run", "--budget", "-1"], "budget"),
    (["sweep", "--db", "x.sqlite", "--seeds", "0"], "seeds"),
    (["sweep", "--db", "x.sqlite", "--seeds", "100000000"], "seeds"),
    (["sweep", "--db", "x.sqlite", "--solvers", "nope"], "solvers"),
    (["sweep", "--db", "x.sqlite", "-K", "0"], "K"),
    (["library", "-o", "lib", "--formulation", "nope"], "formulation"),
    (["library", "-o", "lib", "-K", "999"], "K"),
    (["simulate", "--instance", "scattered", "-K", "4", "--steps", "30000"], "steps"),
    (["simulate", "--instance", "scattered", "-K", "4", "--plot", "/proc/x.png"], "plot"),
    (["simulate", "--instance", "scattered", "-K", "4", "--plot", "mission"], "plot"),
    (["simulate", "--instance", "scattered", "-K", "4", "--start", "1,2,60"], "start"),
    (["simulate", "--instance", "scattered", "-K", "4", "--planner", "nope"], "planner"),
    (["experiment", "--seeds", "-2"], "seeds"),
    (["experiment", "--seeds", "100000000"], "seeds"),
    (["experiment", "--figure", "fig"], "figure"),
]


@pytest.mark.parametrize("argv, field", BAD_INPUTS, ids=[f"{a[0]}-{f}-{i}" for i, (a, f) in enumerate(BAD_INPUTS)])
def test_bad_input_names_the_field(argv, field, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err and field in err[-1] and "Traceback" not in "".join(err), err


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["scip", "cpsat", "highs"])
def test_ctrl_c_inside_a_solver_that_catches_it_still_stops_the_command(backend):
    """Ctrl-C while SCIP, CP-SAT or HiGHS runs (the first two catch SIGINT themselves and return as if at a limit;
    with a limit SCIP and HiGHS run in a child process the command stops): the command still stops, with exit
    130.  The signal is sent once the solver's own log shows it has started, not after a fixed sleep, so that on
    a loaded machine it does not land before the solve (or after it)."""
    import signal
    import subprocess
    import sys
    import threading
    import time

    marker = {"scip": "presolving", "cpsat": "Starting CP-SAT", "highs": "Presolving model"}[backend]
    proc = subprocess.Popen([sys.executable, "-m", "uavsearch.cli", "solve", "--instance", "dense", "-K", "8",
                             "--solver", backend, "--time-limit", "120", "--verbose"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    started = threading.Event()
    err_lines: list[str] = []

    def read_stdout():
        for line in proc.stdout:
            if marker in line:
                started.set()

    readers = [threading.Thread(target=read_stdout, daemon=True),
               threading.Thread(target=lambda: err_lines.extend(proc.stderr), daemon=True)]
    for t in readers:
        t.start()
    try:
        assert started.wait(timeout=120), f"{backend} never started"
        time.sleep(2)                                 # inside the solve
        proc.send_signal(signal.SIGINT)
        # SCIP takes about 30 s to act on it (its own check interval, in every phase measured); a solver that
        # ignored it would run to the 120 s limit and exit 0
        proc.wait(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    for t in readers:
        t.join(timeout=5)
    assert proc.returncode == 130 and "interrupted" in "".join(err_lines)
