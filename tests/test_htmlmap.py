"""The offline HTML map, opened in a real browser (headless Chromium): it renders the path, the steps and the map."""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from uavsearch.cli import main

BROWSER = next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)
if BROWSER is None:
    if os.environ.get("UAVSEARCH_REQUIRE_BROWSER"):            # CI installs Chromium: there a missing one fails
        raise RuntimeError("UAVSEARCH_REQUIRE_BROWSER is set but no chromium is installed")
    pytest.skip("no headless Chromium here (Debian: apt-get install chromium)", allow_module_level=True)

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--virtual-time-budget=4000",
         "--window-size=1000,700"]


def _browser(*args, timeout=90):
    return subprocess.run([BROWSER, *FLAGS, *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("geo", [True, pytest.param(False, marks=pytest.mark.slow)], ids=["earth", "abstract"])
def test_the_map_renders_the_path_and_every_step(tmp_path, geo):
    page = tmp_path / "map.html"
    args = ["plan" if geo else "solve", "--instance", "scattered", "--seed", "3", "-K", "7", "--html", str(page)]
    if geo:
        args += ["--origin", "54.2,-10.4", "--cell-size-m", "40", "--export", str(tmp_path / "m.plan")]
    assert main(args) == 0
    text = page.read_text()
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=\"https?:", text)      # nothing loaded from a network
    dom = _browser("--dump-dom", page.as_uri()).stdout
    assert 'data-ready="1"' in dom and 'data-steps="7"' in dom
    markers = int(re.search(r'data-markers="(\d+)"', dom).group(1))
    assert 1 <= markers <= 7 and dom.count("uavsearch-step") >= markers     # one marker per place a step is
    d = re.search(r'<path class="uavsearch-path[^"]*"[^>]* d="([^"]+)"', dom)
    assert d is not None and d.group(1).count("L") == 6                              # 7 points: M and 6 L
    shot = tmp_path / "map.png"
    _browser(f"--screenshot={shot}", page.as_uri())
    import matplotlib.image as mpimg

    img = (mpimg.imread(shot)[..., :3] * 255).astype(int)
    dark = np.all(img < 40, axis=2).sum()                                           # the path, #111
    blue = np.all(np.abs(img - [30, 144, 255]) < 30, axis=2).sum()                   # the first step's marker
    orange = np.all(np.abs(img - [230, 126, 0]) < 40, axis=2).sum()                  # FOV discs
    assert dark > 300 and blue > 40 and orange > 300, (dark, blue, orange)


def test_a_simulated_mission_map(tmp_path):
    page = tmp_path / "mission.html"
    assert main(["simulate", "--instance", "dense", "--planner", "greedy", "--steps", "12", "--origin", "-33.9,151.3",
                 "--cell-size-m", "30", "--html", str(page)]) == 0
    dom = _browser("--dump-dom", page.as_uri()).stdout
    assert 'data-ready="1"' in dom and 'data-steps="12"' in dom
    assert main(["simulate", "--instance", "dense", "--steps", "3", "--html", str(tmp_path / "x.txt")]) == 2


@pytest.mark.slow
def test_a_team_map_draws_every_aircraft_in_its_colour(tmp_path):
    stage, mission = tmp_path / "stage.html", tmp_path / "mission.html"
    assert main(["solve", "--instance", "scattered", "--seed", "3", "-K", "5", "--aircraft", "2", "--html",
                 str(stage)]) == 0
    dom = _browser("--dump-dom", stage.as_uri()).stdout
    assert 'data-ready="1"' in dom and 'data-tracks="2"' in dom and 'data-steps="10"' in dom
    paths = re.findall(r'<path class="uavsearch-path[^"]*"[^>]* d="([^"]+)"', dom)
    assert len(paths) == 2 and all(p.count("L") == 4 for p in paths)                 # 5 points each
    assert main(["simulate", "--instance", "dense", "--seed", "1", "-K", "3", "--steps", "9", "--aircraft", "2",
                 "--origin", "54.18,7.88", "--cell-size-m", "50", "--html", str(mission)]) == 0
    dom = _browser("--dump-dom", mission.as_uri()).stdout
    assert 'data-ready="1"' in dom and 'data-tracks="2"' in dom and 'data-steps="18"' in dom
    shot = tmp_path / "team.png"
    _browser(f"--screenshot={shot}", mission.as_uri())
    import matplotlib.image as mpimg

    img = (mpimg.imread(shot)[..., :3] * 255).astype(int)
    orange = np.all(np.abs(img - [255, 127, 14]) < 30, axis=2).sum()                 # aircraft 1
    navy = np.all(np.abs(img - [31, 58, 147]) < 30, axis=2).sum()                    # aircraft 2
    assert orange > 200 and navy > 200, (orange, navy)


def test_steps_at_one_place_share_one_marker_so_none_hides_another():
    """A walk back over a node, or two aircraft at one place: one marker, every step in its label and tooltip
    (no browser needed: the markers are computed in Python)."""
    from uavsearch.field.htmlmap import FIRST, SHARED, _markers

    def st(k, x, y):
        return {"k": k, "pos": [y, x], "text": f"step {k}"}

    one = [{"label": "a1", "colour": "#111", "steps": [st(1, 0, 0), st(2, 1, 0), st(3, 0, 0)]}]
    m = _markers(one, team=False)
    assert [mk["label"] for mk in m] == ["1,3", "2"] and m[0]["colour"] == FIRST
    assert m[0]["text"] == "step 1<br>step 3"
    team = [{"label": "a1", "colour": "#f00", "steps": [st(1, 0, 0), st(2, 1, 0)]},
            {"label": "a2", "colour": "#00f", "steps": [st(1, 5, 5), st(2, 1, 0)]}]
    m = _markers(team, team=True)
    assert [mk["label"] for mk in m] == ["1", "a1:2 a2:2", "1"]
    assert m[1]["colour"] == SHARED and m[1]["owner"] == 0 and m[2]["owner"] == 1
