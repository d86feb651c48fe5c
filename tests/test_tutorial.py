"""docs/tutorial.md runs, cell by cell, as CI's copy of the notebook: it can never go stale."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import matplotlib.image as mpimg
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _runner():
    spec = importlib.util.spec_from_file_location("run_tutorial", ROOT / "docs" / "run_tutorial.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow                      # quick-suite budget: CI's slow set runs it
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


@pytest.mark.slow
def test_the_tutorial_runs_under_a_real_kernel_anywhere(tmp_path):
    """The tutorial as a Jupyter notebook (jupytext), executed by a real kernel (nbclient) in an empty
    temporary folder: no prepared directory, no custom runner; its figures land beside it in img/."""
    jupytext = pytest.importorskip("jupytext")
    nbclient = pytest.importorskip("nbclient")
    nb = jupytext.read(ROOT / "docs" / "tutorial.md")
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    made = sorted(p.name for p in (tmp_path / "img").iterdir())
    assert made == ["tutorial-backflight.png", "tutorial-corrected.png", "tutorial-lattice.png",
                    "tutorial-mission.png", "tutorial-team.png"]
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
