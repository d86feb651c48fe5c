"""The backends by name, as a table (the idea of cvxpy's ``defines.py``): no import cycle.

:mod:`.base` holds the abstract classes and imports no backend; each backend
module imports :mod:`.base`; this table names the module and class of each
backend, imported on first use.  Listing order is the table's order.
"""

from __future__ import annotations

import importlib

from ..errors import InputError

#: name -> "module:Class"; the order is the listing order (tables, ``--solver all``).
BACKENDS: dict[str, str] = {
    "highs": "uavsearch.solvers.highs:HighsBackend",
    "scip": "uavsearch.solvers.scip:ScipBackend",
    "cpsat": "uavsearch.solvers.cpsat:CpSatBackend",
    "cvxpy": "uavsearch.solvers.cvxpy_backend:CvxpyBackend",
    "gurobi": "uavsearch.solvers.gurobi:GurobiBackend",
    "bnb": "uavsearch.solvers.bnb:BranchAndBoundBackend",
    "enumerate": "uavsearch.solvers.enumeration:EnumerationBackend",
}
#: backends outside the ``all`` extra (commercial, or heavy): listed when installed, never required
OPTIONAL: frozenset[str] = frozenset({"gurobi"})
#: what to install for a backend's package (the project's extra, not the bare solver package)
INSTALL_HINT = {"highs": 'pip install uavsearch', "scip": 'pip install "uavsearch[scip]"',
                "cpsat": 'pip install "uavsearch[cpsat]"', "cvxpy": 'pip install "uavsearch[cvxpy]"',
                "gurobi": 'pip install "uavsearch[gurobi]"',
                "bnb": "pip install uavsearch", "enumerate": "pip install uavsearch"}
_classes: dict = {}


def backend_names() -> list[str]:
    return list(BACKENDS)


def get_backend_class(name: str):
    """The class of the named backend (importing its module, not its solver package)."""
    if name not in BACKENDS:
        raise InputError("solver", name, f"unknown; choose one of {', '.join(BACKENDS)}")
    if name not in _classes:
        module, cls = BACKENDS[name].split(":")
        _classes[name] = getattr(importlib.import_module(module), cls)
    return _classes[name]


def backend_classes() -> dict:
    return {n: get_backend_class(n) for n in BACKENDS}


def get_backend(name: str):
    """An instance of the named backend; clear errors for unknown or uninstalled ones."""
    cls = get_backend_class(name)
    cls.require()
    return cls()


def available_backends(include_oracle: bool = False) -> list[str]:
    return [n for n, c in backend_classes().items() if c.available() and (include_oracle or n != "enumerate")]


def missing_backends() -> list[str]:
    """Backends whose solver package is not installed."""
    return [n for n, c in backend_classes().items() if not c.available()]
