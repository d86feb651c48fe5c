"""The spec printed as algebra: rows checked as text against rows written by hand on a tiny instance."""

from __future__ import annotations

import numpy as np
import pytest

from uavsearch.cli import main
from uavsearch.models import build_spec
from uavsearch.problem import build_problem
from uavsearch.scenario import Drift, Platform, Scenario, Sensor


def _tiny():
    prior = np.zeros((6, 9))
    prior[2:4, 3:6] = 1.0 / 6
    sc = Scenario(prior=prior, drift=Drift(0, 0), sensor=Sensor.paper(), platform=Platform(speed=4.0), name="tiny")
    return build_problem(sc, 3, tau=0.0)


def test_printed_rows_match_rows_written_by_hand():
    p = _tiny()
    spec = build_spec(p, "paper-corrected")
    ids = [int(v) for v in p.nodes]
    assert len(ids) < 12                                    # a handful of nodes: rows a student can check
    # (11) at t = 1: one waypoint per time
    assert spec.show("one_node_per_step", [0]) == "(11)[t=1]: " + " + ".join(f"z_v[t=1,v={v}]" for v in ids) + " <= 1"
    # (12) at t = 1: z^1 summed minus z^2 summed <= 0
    row12 = " + ".join(f"z_v[t=1,v={v}]" for v in ids) + " - " + " - ".join(f"z_v[t=2,v={v}]" for v in ids) + " <= 0"
    assert spec.show("walk_continues", [0]) == "(12)[t=1]: " + row12
    # (14) at t = 2 for the first node: z_v^1 + sum over the closed neighbourhood at t = 3
    v = ids[0]
    nbr = sorted({v, *[int(w) for w in p.lattice.neighbours()[v] if w >= 0 and int(w) in ids]})
    expect = f"(14)[t=2,v={v}]: z_v[t=1,v={v}] + " + " + ".join(f"z_v[t=3,v={w}]" for w in nbr) + " <= 1"
    assert spec.show("kinematics", [0]) == expect
    # (17): at least two waypoints
    assert spec.show("two_waypoints").startswith("(17): z_v[t=1,") and spec.show("two_waypoints").endswith(">= 2")


def test_print_spec_is_a_short_overview():
    spec = build_spec(_tiny(), "paper-corrected")
    text = str(spec)
    assert len(text) < 2000 and "(13)" in text and "adjacency" in text and text.count("\n") == len(spec.families) + 1
    assert repr(spec).startswith("<BILPSpec paper-corrected")


def test_show_command(capsys):
    assert main(["show", "--instance", "scattered", "-K", "3", "--family", "kinematics", "--rows", "2"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 2 and out[0].startswith("(14)[t=2,v=")
    assert main(["show", "--instance", "scattered", "-K", "3", "--family", "nope"]) == 2


def test_drop_a_family_resolve_and_see_the_rules_the_walk_breaks():
    from uavsearch.scenario import scattered_instance
    from uavsearch.solvers import solve

    p = build_problem(scattered_instance(3), 6, dilated=False)
    ref = solve(p, "bnb")
    spec = build_spec(p, "paper-corrected")
    relaxed = spec.without("adjacency", "kinematics")
    assert [f.name for f in relaxed.families] == [f.name for f in spec.families if f.name not in ("adjacency", "kinematics")]
    r = solve(p, "highs", "paper-corrected", spec=relaxed, check="warn")
    assert r.walk is not None and r.extra["broken_rules"]            # it flies a walk the paper forbids
    assert "breaks" in r.message and r.objective >= ref.objective - 1e-9
    strict = solve(p, "highs", "paper-corrected", spec=relaxed)
    assert strict.status.value == "error" and strict.walk is None
    back = relaxed.replace(spec.families[3])                         # put (13) back
    assert "adjacency" in [f.name for f in back.families]


def test_the_model_renders_in_the_papers_notation():
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.mathtext import MathTextParser

    parser = MathTextParser("agg")
    p = _tiny()
    for form in ("paper-corrected", "paper", "flow", "flow-fixed"):
        spec = build_spec(p, form)
        tex = spec.to_latex()
        assert tex.startswith("\\begin{align*}") and tex.endswith("\\end{align*}") and "(9)" in tex
        md = spec.to_markdown()
        for f in spec.families:
            assert f.math is not None, (form, f.name)       # every family has its general form
            assert f.equation in tex and f.equation in md and f.math.latex in tex
            parser.parse(f"${f.math.display()}$")           # and it is valid mathtext (a real parser)
    kin = {form: next(f for f in build_spec(p, form).families if f.name == "kinematics").math.latex
           for form in ("paper-corrected", "paper")}
    assert "N[v]" in kin["paper-corrected"] and "a_{vv'}" in kin["paper"]


@pytest.mark.slow                      # quick-suite budget: CI's slow set runs it
def test_solve_plot_and_without_from_the_shell(tmp_path, capsys):
    import matplotlib.image as mpimg

    png = tmp_path / "walk.png"
    args = ["solve", "--instance", "scattered", "--seed", "3", "-K", "5", "--solver", "highs"]
    assert main(args + ["--plot", str(png)]) == 0
    img = mpimg.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 600 and img[..., :3].std() > 0.05     # a real picture, not blank
    out = capsys.readouterr().out
    assert "breaks:" not in out
    relaxed = tmp_path / "relaxed.png"
    assert main(args + ["--without", "kinematics,adjacency", "--plot", str(relaxed)]) == 0
    out = capsys.readouterr().out
    assert "breaks: step" in out and "eq. (13)" in out and relaxed.stat().st_size > 10_000
    assert main(["solve", "--instance", "scattered", "-K", "3", "--without", "kinematics"]) == 2     # bnb cannot
    assert "without" in capsys.readouterr().err
    assert main(args + ["--without", "nope"]) == 2
    assert main(args + ["--plot", str(tmp_path / "walk.txt")]) == 2
