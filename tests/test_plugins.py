"""Third-party backends plug in (entry point ``uavsearch.backends``) and are checked by ``uavsearch conformance``:
the worked example, ``examples/scipy_milp_backend`` (scipy.optimize.milp in a few dozen lines)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from uavsearch.cli import main
from uavsearch.errors import InputError

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "scipy_milp_backend"


@pytest.fixture
def scipy_milp(monkeypatch):
    """The example registered in this process as an entry point would register it; removed afterwards."""
    from uavsearch.solvers import registry

    monkeypatch.syspath_prepend(str(EXAMPLE))
    registry.register_backend("scipy-milp", "uavsearch_scipy_milp:ScipyMilpBackend")
    yield "scipy-milp"
    registry.BACKENDS.pop("scipy-milp", None)
    registry._classes.pop("scipy-milp", None)
    registry._plugins.remove("scipy-milp")


#: two cheap cases for the quick run (a rotary-wing relocation, and a map of mass 1e-6); the slow set runs all eight
CHEAP = ["--case", "rotary-wing-dense-l4-reloc-s5", "--case", "rotary-wing-scattered-l4-state-scaled1e-06-s22"]


def test_a_plugin_backend_passes_the_conformance_cases(scipy_milp, capsys):
    assert main(["conformance", "--solver", scipy_milp, "--quick", "--formulation", "flow,paper-corrected", *CHEAP]) == 0
    out = capsys.readouterr().out
    assert "| flow | 2 | 2 | 0 | 0 |" in out and "| paper-corrected | 2 | 2 | 0 | 0 |" in out and "passed" in out
    assert main(["conformance", "--solver", scipy_milp, "--case", "no-such-case"]) == 2


@pytest.mark.slow
def test_a_plugin_backend_passes_every_quick_case(scipy_milp):
    from uavsearch.bench.conformance import quick_cases, run

    rows = run(scipy_milp, ["flow-fixed"], quick=True)
    assert len(rows) == len(quick_cases()) == 8
    assert all(r.outcome == "pass" for r in rows), [r for r in rows if r.outcome != "pass"]


def test_a_wrong_backend_fails_conformance_and_exits_1(scipy_milp, monkeypatch, capsys):
    """A backend that returns a worse walk as optimal, or a wrong bound, is caught by the checks."""
    import uavsearch_scipy_milp as m

    real = m.ScipyMilpBackend.solve_spec

    def lying(self, spec, options):
        raw = real(self, spec, options)
        raw.bound = None if raw.bound is None else raw.bound * 1.5       # a bound that is no proof
        return raw

    monkeypatch.setattr(m.ScipyMilpBackend, "solve_spec", lying)
    assert main(["conformance", "--solver", scipy_milp, "--quick", "--formulation", "flow-fixed", *CHEAP]) == 1
    out = capsys.readouterr().out
    # the package's own status rules see through the lie first (a bound far above the walk is no proof), and the
    # conformance check names it
    assert "FAIL: flow-fixed on" in out and "not optimal" in out and "FAILED: 0 pass, 2 fail" in out


def test_plugins_cannot_take_a_built_in_name():
    from uavsearch.models.registry import FORMULATIONS, register_formulation
    from uavsearch.solvers.registry import register_backend

    with pytest.raises(InputError, match="built-in"):
        register_backend("highs", "x:Y")
    with pytest.raises(InputError, match="built-in"):
        register_formulation(FORMULATIONS["flow"])


@pytest.mark.slow
def test_the_example_installs_and_registers_by_its_entry_point(tmp_path):
    """pip installs the example (its build backend, setuptools, comes from the package index) and a fresh process
    finds it through the entry point, with nothing registered by hand."""
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(target), str(EXAMPLE)], check=True, timeout=600)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(target), os.environ.get("PYTHONPATH", "")])}
    r = subprocess.run([sys.executable, "-c", "from uavsearch.cli import main; raise SystemExit(main())",
                        "conformance", "--solver", "scipy-milp", "--quick", "--formulation", "flow-fixed"],
                       capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "| flow-fixed | 8 | 8 | 0 | 0 |" in r.stdout
