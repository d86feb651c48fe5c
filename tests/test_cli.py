import json
import subprocess
import sys

import pytest

from uavsearch.cli import main
from uavsearch.scenario import scattered_instance, scenario_to_dict


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_solve_all_backends_agree_and_print_json(capsys):
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "--seed", "3", "-K", "3", "--solver", "all",
                       "--json")
    assert code == 0
    data = json.loads(out)
    assert data["agree"] is True
    from uavsearch.solvers import available_backends

    assert [r["solver"] for r in data["results"]] == [s for s in available_backends() if s != "enumerate"]
    objs = {round(r["objective"], 9) for r in data["results"]}
    assert len(objs) == 1
    for r in data["results"]:
        assert r["status"] == "optimal" and len(r["walk"]) == 3
        assert (r["model_size"] is None) == (r["solver"] == "bnb")  # a native solver builds no model


@pytest.mark.slow                      # quick-suite budget: CI's slow set runs it
def test_root_lp_reports_the_lp_over_walks_equal_to_the_flow_lp(capsys):
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "-K", "4", "--solver", "highs", "--formulation", "flow",
                       "--root-lp", "--json")
    assert code == 0
    d = json.loads(out)
    (walk_lp,) = d["walk_lp"]
    assert walk_lp["formulations"] == ["flow"] and walk_lp["converged"]
    assert walk_lp["bound"] == pytest.approx(d["extra"]["root_lp_bound"], rel=1e-7)
    assert walk_lp["bound"] >= d["objective"] - 1e-12 and walk_lp["subgradient_bound"] >= walk_lp["bound"] - 1e-12
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "-K", "4", "--root-lp")
    assert code == 0 and "LP over walks" in out and "converged" in out
    # the printed (14) flies back as well: its own LP over walks, a bound on its own optimum
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "-K", "4", "--solver", "bnb", "--formulation",
                       "paper", "--root-lp", "--json")
    d = json.loads(out)
    (walk_lp,) = d["walk_lp"]
    assert walk_lp["formulations"] == ["paper"] and len(walk_lp["turns"]) == 4
    assert walk_lp["bound"] >= d["objective"] - 1e-12


def test_solve_prints_size_status_and_walk(capsys):
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "--seed", "1", "-K", "3", "--solver", "highs",
                       "--platform", "rotary-wing")
    assert code == 0
    assert "model paper-corrected:" in out and "| highs |" in out and "optimal" in out and "k=3" in out


def test_single_solver_json_has_the_result_at_top_level(capsys):
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "--seed", "2", "-K", "3", "--json")
    d = json.loads(out)
    assert code == 0
    for key in ("status", "objective", "bound", "gap", "build_seconds", "solve_seconds", "nodes", "walk",
                "model_size"):
        assert key in d


def test_start_state_and_relocation_from_the_cli(capsys):
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "--seed", "3", "-K", "3",
                       "--start", "18,17.32,60", "--json")
    assert code == 0, out
    d = json.loads(out)
    assert d["problem"]["start"].startswith("state") and d["walk"][0]["k"] == 1
    code, out, _ = run(capsys, "solve", "--instance", "scattered", "--seed", "3", "-K", "3",
                       "--start", "0,0", "--relocation-speed", "8", "--json")
    assert code == 0 and json.loads(out)["problem"]["start"].startswith("relocate")


@pytest.mark.parametrize("argv, field", [
    (["-K", "0"], "K=0"),
    (["--solver", "nosuchsolver"], "solver='nosuchsolver'"),
    (["--formulation", "magic"], "formulation='magic'"),
    (["--time-limit", "0"], "time_limit=0"),
    (["--time-limit", "-3"], "time_limit=-3"),
    (["--start", "900,900,0"], "start="),
    (["--start", "5,5,45"], "start.heading=45"),
    (["--instance", "no/such/file.json"], "instance='no/such/file.json'"),
    (["--tau", "5"], "tau=5"),
])
def test_bad_input_exits_2_with_the_field_named(capsys, argv, field):
    code, out, err = run(capsys, "solve", "--instance", "scattered", "-K", "3", *argv) if "--instance" not in argv \
        else run(capsys, "solve", "-K", "3", *argv)
    assert code == 2
    assert field in err and "Traceback" not in err


@pytest.mark.parametrize("mutate, field", [
    (lambda d: d["prior"][0].__setitem__(0, float("nan")), "prior"),
    (lambda d: d["prior"][0].__setitem__(0, -0.5), "prior"),
    (lambda d: d["prior"][0].__setitem__(0, 2.0), "prior"),
    (lambda d: d.pop("sensor"), "sensor"),
    (lambda d: d["grid"].__setitem__("nx", "36"), "grid.nx"),
])
def test_bad_instance_file_exits_2(capsys, tmp_path, mutate, field):
    d = scenario_to_dict(scattered_instance(0))
    mutate(d)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    code, _, err = run(capsys, "solve", "--instance", str(p), "-K", "3")
    assert code == 2 and f"{field}=" in err


def test_instance_and_export_commands(capsys, tmp_path):
    inst = tmp_path / "s.json"
    assert run(capsys, "instance", "--instance", "scattered", "--seed", "5", "-o", str(inst))[0] == 0
    for fmt in ("mps", "lp"):
        out = tmp_path / f"m.{fmt}"
        code, text, _ = run(capsys, "export", "--instance", str(inst), "-K", "3", "-o", str(out))
        assert code == 0 and out.stat().st_size > 0 and "nonzeros" in text


def test_console_script_runs_the_readme_command():
    proc = subprocess.run([sys.executable, "-m", "uavsearch.cli", "solve", "--instance", "scattered", "--seed", "0",
                           "-K", "3", "--solver", "highs"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "optimal" in proc.stdout


def test_help_reads_right_every_option_has_help_and_each_default_is_printed_once():
    import argparse

    from uavsearch.cli import build_parser

    parser = build_parser()
    top = parser.format_help()
    assert "``" not in top and "Exit status" in top
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sp in sub.choices.items():
        assert name in top
        for action in sp._actions:
            if action.option_strings:
                assert action.help, (name, action.option_strings)
        for line in sp.format_help().splitlines():
            assert line.count("default") <= 1, (name, line)
            assert "(default: None)" not in line and "(default: )" not in line
    solve_help = sub.choices["solve"].format_help()
    assert "flow-fixed" in solve_help and "paper-fixed" in solve_help


def test_json_is_strict_and_carries_its_provenance(capsys, tmp_path):
    import math

    from uavsearch.scenario import scenario_to_dict

    d = scenario_to_dict(scattered_instance(3))
    d.setdefault("meta", {}).update({"name": "not-the-name", "shape": [1, 1], "note": math.nan})
    path = tmp_path / "inst.json"
    path.write_text(json.dumps(d))
    code, out, _ = run(capsys, "solve", "--instance", str(path), "-K", "3", "--json")
    assert code == 0
    data = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    meta = data["meta"]
    assert meta["schema_version"] == "1" and meta["uavsearch"] and meta["machine"]["cpus"] >= 1
    assert meta["options"]["threads"] == 1 and meta["solver_versions"]["bnb"].startswith("uavsearch")
    assert data["instance"]["name"] != "not-the-name" and data["instance"]["shape"] != [1, 1]
    assert data["instance"]["note"] is None
    assert data["termination"] == "optimal" and data["primal"] == "proved_optimum" and len(data["walks"]) == 1
