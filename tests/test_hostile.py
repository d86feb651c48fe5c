"""Hostile input, the quick slice: particle files, mission files an autopilot would fly, team exports.

Each bad input is refused with exit 2 and one line naming the field and the value (or an ``InputError`` from the
Python API), never a traceback, a silently wrong plan or half a mission."""

import codecs
from pathlib import Path

import numpy as np
import pytest

from uavsearch.cli import main
from uavsearch.errors import InputError
from uavsearch.field.missionfile import GeoWaypoint, check_waypoints, write_team_missions
from uavsearch.scenario import Scenario
from uavsearch.scenario.particles import ParticleCloud, read_particles

GOOD = "particle,time,x,y\n0,0,3.5,4.5\n0,1,4.5,4.5\n1,0,5.5,6.5\n1,1,6.5,6.5\n"


def _write(tmp_path, text, name="cloud.csv", encoding="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(encoding) if encoding else text)
    return p


def test_a_utf8_file_with_a_byte_order_mark_reads_like_plain_utf8(tmp_path):
    plain = read_particles(_write(tmp_path, GOOD, "a.csv"))
    bom = read_particles(_write(tmp_path, codecs.BOM_UTF8 + GOOD.encode(), "b.csv", encoding=None))
    assert np.array_equal(plain.x, bom.x, equal_nan=True) and np.array_equal(plain.weight, bom.weight)


@pytest.mark.parametrize("text, encoding, says", [
    (GOOD + "0,1,4.5,5.5\n", "utf-8", "repeats particle '0' at step 1"),
    ("particle,time,x,y\n0,inf,1,1\n", "utf-8", "particles.time"),
    ("particle,time,x,y\n0,0,inf,1\n", "utf-8", "infinite position"),
    ("particle,time,x,y,weight\n0,0,1,1,nan\n1,0,2,2,nan\n", "utf-8", "particles.weight"),
    ("particle,time,x,y\nÄ,0,1,1\n", "latin-1", "is not UTF-8"),
    ("particle,time,x,y\n0,0,1,1\n", "utf-16", "is not UTF-8"),
    ("particle,time,x,y\n1,0\n", "utf-8", "line 2.*missing"),       # a short row (found by tests/test_fuzz.py)
])
def test_bad_particle_files_are_refused_naming_the_field(tmp_path, text, encoding, says):
    with pytest.raises(InputError, match=says):
        read_particles(_write(tmp_path, text, encoding=encoding))


def test_a_cloud_with_no_particle_inside_the_area_is_refused():
    cloud = ParticleCloud(np.full((2, 3), 500.0), np.full((2, 3), 500.0), np.full(3, 1 / 3))
    with pytest.raises(InputError, match="none is inside"):
        Scenario.from_particles(cloud, (10, 10), 1.0)


def _wp(seq, lat, lon, t):
    return GeoWaypoint(seq, seq, lat, lon, 100.0, t, None, float(seq), 0.0)


@pytest.mark.parametrize("wps, says", [
    ([_wp(1, 54.0, 7.0, 0.0), _wp(2, 91.0, 7.0, 20.0)], "not on the globe"),
    ([_wp(1, 54.0, 7.0, 0.0), _wp(2, 54.0, float("inf"), 20.0)], "not on the globe"),
    ([_wp(1, 54.0, 7.0, 0.0), _wp(2, 54.0, 7.1, float("inf"))], "time"),
    ([_wp(1, 54.0, 7.0, 20.0), _wp(2, 54.0, 7.1, 20.0)], "does not follow"),
])
def test_waypoints_an_autopilot_must_not_fly_are_refused(wps, says):
    with pytest.raises(InputError, match=says):
        check_waypoints(wps)


def test_a_map_too_large_for_its_projection_gives_no_mission_file(tmp_path, capsys):
    out = tmp_path / "m.plan"
    code = main(["solve", "--instance", "scattered", "-K", "3", "--origin", "54,7", "--cell-size-m", "1e7",
                 "--export", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "cell_size_m" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    # within the bounds of the field, but a map too large for its projection: still no mission file
    from uavsearch.field.missionfile import GeoWaypoint as W

    with pytest.raises(InputError, match="too large for its projection"):
        class _Geo:
            metres_per_unit = 1.0

            @staticmethod
            def distance_m(a, b):
                return 2.0 * ((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5

        class _Sc:
            geo = _Geo()

        check_waypoints([W(1, 1, 54.0, 7.0, 100.0, 0.0, None, 0.0, 0.0), W(2, 2, 54.0, 7.1, 100.0, 20.0, None, 4.0, 0.0)],
                        _Sc())


def test_a_team_export_is_all_or_none(tmp_path):
    good = [_wp(1, 54.0, 7.0, 0.0), _wp(2, 54.0, 7.01, 20.0)]
    bad = [_wp(1, 54.0, 7.0, 0.0), _wp(2, 95.0, 7.01, 20.0)]
    with pytest.raises(InputError):
        write_team_missions(tmp_path / "team.geojson", [(good, None), (bad, None)])
    assert list(Path(tmp_path).iterdir()) == []


def _sqlite(path, sql):
    import sqlite3

    db = sqlite3.connect(path)
    for stmt in sql:
        db.execute(stmt)
    db.commit()
    db.close()


def test_result_databases_that_are_not_ours_are_refused_and_never_changed(tmp_path, capsys):
    import os
    import sqlite3

    foreign = tmp_path / "app.db"
    _sqlite(foreign, ["create table users (id integer)"])
    random_bytes = tmp_path / "random.db"
    random_bytes.write_bytes(os.urandom(4096))
    empty = tmp_path / "empty.db"
    empty.write_bytes(b"")
    cols = ("key TEXT PRIMARY KEY, instance, seed, K, platform, start, formulation, backend, time_limit, options, "
            "version, status, objective, bound, gap, build_seconds, solve_seconds, nodes, variables, constraints, "
            "nonzeros, message, result, finished_at")
    typed = tmp_path / "typed.db"
    _sqlite(typed, [f"create table runs ({cols})", "insert into runs (key, instance, seed, K) values ('a', 'dense', 'x', NULL)"])
    ours = tmp_path / "ours.db"
    assert main(["sweep", "--db", str(ours), "--instances", "scattered", "--seeds", "1", "-K", "3",
                 "--solvers", "bnb", "--formulations", "paper-corrected", "--no-progress"]) == 0
    truncated = tmp_path / "truncated.db"
    truncated.write_bytes(ours.read_bytes()[:1500])
    for db, says in ((foreign, "another application's database"), (random_bytes, "not a SQLite database"),
                     (empty, "no runs to report"), (typed, "not an integer"), (truncated, "damaged or truncated")):
        capsys.readouterr()
        assert main(["report", "--db", str(db), "-o", str(tmp_path / "r.md")]) == 2, db
        err = capsys.readouterr().err
        assert says in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert main(["sweep", "--db", str(foreign), "--seeds", "1", "-K", "3", "--dry-run"]) == 2
    tables = [t for (t,) in sqlite3.connect(foreign).execute("select name from sqlite_master")]
    assert tables == ["users"]                            # no runs table added to another application's file
    assert main(["report", "--db", str(ours), "-o", str(tmp_path / "r.md")]) == 0


def test_the_library_refuses_what_the_command_line_refuses(tmp_path):
    """The instance overrides, the team file and the size guard live in the library: a Python caller is refused
    alike, naming the field (the command line only parses and prints)."""
    import json

    from uavsearch.errors import InputError
    from uavsearch.problem import build_problem
    from uavsearch.problem.team import read_team_file, team_from_specs
    from uavsearch.scenario import Platform
    from uavsearch.scenario.overrides import open_instance, with_overrides

    sc = with_overrides(open_instance("dense", 0), platform="rotary-wing", eta=0.8, origin="54.1,7.6")
    assert sc.platform.kind == "rotary-wing" and sc.sensor.eta == 0.8 and sc.geo is not None
    with pytest.raises(InputError, match="origin"):
        with_overrides(sc, origin="north")
    with pytest.raises(InputError, match="relocation_speed"):
        with_overrides(sc, relocation_speed=sc.platform.speed / 2)
    with pytest.raises(InputError, match="instance"):
        open_instance(str(tmp_path / "missing.json"))
    f = tmp_path / "team.json"
    f.write_text(json.dumps({"aircraft": [{"kind": "fixed-wing"}, {"relocation_speed": "fast"}]}))
    with pytest.raises(InputError, match=r"team\.aircraft\[1\]\.relocation_speed"):
        read_team_file(f, Platform())
    f.write_text(json.dumps({"aircraft": [{"kind": "rotary-wing", "start": "30,10"}], "separation": False}))
    platforms, starts, sep = read_team_file(f, Platform())
    assert platforms[0].kind == "rotary-wing" and sep is False and len(starts) == 1
    with pytest.raises(InputError, match=r"platform\[0\]\.speed"):
        team_from_specs(["fixed-wing:slow"], Platform())
    with pytest.raises(InputError, match="K"):
        build_problem(open_instance("dense", 0), 201)


def test_solver_options_cannot_break_the_promises_the_package_keeps(capsys):
    """A --solver-option that would override the time limit, the gap, the threads, the seed or the Ctrl-C handling
    is refused naming the option to use instead; a non-finite value is refused; an ordinary option passes."""
    from uavsearch.errors import InputError
    from uavsearch.problem import build_problem
    from uavsearch.scenario import scattered_instance
    from uavsearch.solvers import SolveOptions, solve

    p = build_problem(scattered_instance(1), 3)
    for backend, key, value, hint in (("highs", "time_limit", 1e9, "--time-limit"), ("highs", "threads", 8, "--threads"),
                                      ("scip", "limits/time", 1e9, "--time-limit"), ("cpsat", "catch_sigint_signal",
                                                                                     True, "Ctrl-C"),
                                      ("cpsat", "num_workers", 8, "--threads"), ("highs", "MIP_REL_GAP", 0.5, "--gap")):
        with pytest.raises(InputError, match=f"^solver_option='{key}=.*{hint}"):
            solve(p, backend, options=SolveOptions(solver_options={key: value}))
    with pytest.raises(InputError, match="finite"):
        solve(p, "highs", options=SolveOptions(solver_options={"mip_heuristic_effort": float("nan")}))
    assert solve(p, "highs", options=SolveOptions(solver_options={"mip_heuristic_effort": 0.1})).status.value == "optimal"
    assert main(["solve", "--instance", "scattered", "-K", "3", "--solver", "highs", "--solver-option",
                 "time_limit=1000"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "time_limit=1000" in err[0] and "--time-limit" in err[0]


@pytest.mark.filterwarnings("ignore:Animation was deleted")     # the stand-in save renders no frame
def test_a_gif_on_a_full_disk_leaves_nothing_behind(tmp_path, capsys, monkeypatch):
    """The disk fills while the GIF is written: one line naming the file, exit 2, and no part GIF or temporary
    file in the folder (the GIF is written whole or not at all)."""
    pytest.importorskip("matplotlib")
    import errno

    from matplotlib import animation

    def full(self, filename, *args, **kwargs):
        Path(filename).write_bytes(b"GIF89a" + b"\0" * 100)       # part of a file, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(animation.Animation, "save", full)
    gif = tmp_path / "mission.gif"
    code = main(["simulate", "--instance", "scattered", "--seed", "3", "-K", "2", "--steps", "3", "--planner",
                 "greedy", "--gif", str(gif)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "gif=" in err and "No space left" in err
    assert list(tmp_path.iterdir()) == []
    import gc

    gc.collect()                  # the animation that rendered nothing warns when collected: here, not later


@pytest.mark.parametrize("content", [b'{"type": "FeatureCollection", "features": []}', b"\xff\xfe\x00garbage",
                                     b'{"runs": [1, 2]}', b"[]", b"{"])
def test_an_experiment_reads_only_its_own_results_file(tmp_path, capsys, content):
    """``experiment --out`` resumes from a file it wrote; another program's JSON, a broken file or a device is
    refused in one line and left as it was."""
    out = tmp_path / "other.json"
    out.write_bytes(content)
    code = main(["experiment", "--out", str(out), "--instances", "scattered", "-K", "2", "--seeds", "1",
                 "--steps", "2", "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "output=" in err and "not a uavsearch experiment file" in err
    assert out.read_bytes() == content


def test_an_experiment_refuses_a_device_as_its_results_file(capsys):
    code = main(["experiment", "--out", "/dev/zero", "--instances", "scattered", "-K", "2", "--seeds", "1",
                 "--steps", "2", "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "/dev/zero" in err


@pytest.mark.parametrize("solver,option", [("scip", "limits/nodes=-5"), ("scip", "not/a/parameter=1"),
                                           ("cvxpy", "no_such_option=1"), ("highs", "presolve=maybe"),
                                           ("cpsat", "linearization_level=abc")])
def test_a_solver_option_the_solver_refuses_is_one_line_before_the_solve(solver, option, capfd):
    """Refused by the solver's own option check before any solve: exit 2, one line naming the option (SCIP's own
    C error line is kept off the terminal; CVXPY's HiGHS options are checked by HiGHS first)."""
    pytest.importorskip({"scip": "pyscipopt", "cvxpy": "cvxpy", "highs": "highspy", "cpsat": "ortools"}[solver])
    code = main(["solve", "--instance", "scattered", "--seed", "3", "-K", "3", "--solver", solver, "--formulation",
                 "flow", "--solver-option", option])
    out, err = capfd.readouterr()
    assert code == 2 and err.count("\n") == 1 and f"solver_option='{option}'" in err, err


def test_a_particle_grid_too_large_is_refused_before_its_map_is_built():
    """100000 x 100000 cells would be a 74.5 GiB map: refused naming the shape, before anything is allocated."""
    with pytest.raises(InputError, match="^shape=.*at most"):
        Scenario.from_particles(ParticleCloud(np.full((2, 3), 5.0), np.full((2, 3), 5.0), np.full(3, 1 / 3)),
                                (100_000, 100_000))
