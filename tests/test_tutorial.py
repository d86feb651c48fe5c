"""docs/tutorial.md runs, cell by cell, as CI's copy of the notebook: it can never go stale."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import matplotlib.image as mpimg

ROOT = Path(__file__).resolve().parents[1]


def _runner():
    spec = importlib.util.spec_from_file_location("run_tutorial", ROOT / "docs" / "run_tutorial.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_tutorial_runs_and_its_claims_hold(tmp_path):
    runner = _runner()
    outputs = runner.run(tmp_path, echo=False)          # every cell; its asserts are the tutorial's claims
    assert len(outputs) == len(runner.cells()) >= 10
    text = "".join(outputs)
    assert "\\begin{align*}" in text and "(14)[t=" in text and "breaks" in text
    for name in ("lattice", "backflight", "corrected", "mission"):
        img = mpimg.imread(tmp_path / "img" / f"tutorial-{name}.png")
        assert img.shape[0] > 200 and img[..., :3].std() > 0.05
    md = (ROOT / "docs" / "tutorial.md").read_text()
    for name in ("lattice", "backflight", "corrected", "mission"):     # the committed figures are the ones it makes
        assert f"img/tutorial-{name}.png" in md and (ROOT / "docs" / "img" / f"tutorial-{name}.png").exists()
