"""The optional OpenDrift example runs end to end where OpenDrift is installed (it is not a dependency)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

pytest.importorskip("opendrift")

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_leeway_drift_then_plan(tmp_path):
    spec = importlib.util.spec_from_file_location("opendrift_leeway", ROOT / "examples" / "opendrift_leeway.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main([str(tmp_path), "-K", "6"]) == 0
    plan = json.loads((tmp_path / "search.plan").read_text())
    assert len([i for i in plan["mission"]["items"] if i["command"] == 16]) == 6
    assert (tmp_path / "search.html").stat().st_size > 100_000
