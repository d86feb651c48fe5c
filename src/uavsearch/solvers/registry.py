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
    "sequential": "uavsearch.solvers.team:SequentialBackend",
}
#: backends outside the ``all`` extra (commercial, or heavy): listed when installed, never required
OPTIONAL: frozenset[str] = frozenset({"gurobi"})
#: what to install for a backend's package (the project's extra, not the bare solver package)
INSTALL_HINT = {"highs": 'pip install uavsearch', "scip": 'pip install "uavsearch[scip]"',
                "cpsat": 'pip install "uavsearch[cpsat]"', "cvxpy": 'pip install "uavsearch[cvxpy]"',
                "gurobi": 'pip install "uavsearch[gurobi]"',
                "bnb": "pip install uavsearch", "enumerate": "pip install uavsearch",
                "sequential": "pip install uavsearch"}
_classes: dict = {}

#: the entry-point group a third-party package registers its backends under, name -> "module:Class", e.g. in its
#: pyproject.toml: ``[project.entry-points."uavsearch.backends"] scipy-milp = "mypkg.backend:ScipyMilpBackend"``
ENTRY_POINT_GROUP = "uavsearch.backends"
_plugins: list[str] = []          # the names registered from entry points, once loaded
_plugins_loaded = False


def _load_plugins() -> None:
    """Add the backends of installed packages' entry points (once per process); a plugin never replaces a built-in
    name (it is skipped, with a warning)."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    import warnings
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in BACKENDS:
            warnings.warn(f"uavsearch: the plug-in backend {ep.name!r} ({ep.value}) is not registered: the name is "
                          "taken", stacklevel=2)
            continue
        register_backend(ep.name, ep.value, f"pip install {ep.dist.name}" if ep.dist is not None else "")


def register_backend(name: str, target: str, install_hint: str = "") -> None:
    """Register a backend class ``"module:Class"`` under ``name`` (what an entry point does, callable from Python,
    e.g. in a notebook or a test); a built-in name cannot be taken."""
    if not isinstance(name, str) or not name or ":" not in str(target):
        raise InputError("backend", name, 'needs a name and a "module:Class" target')
    if name in BACKENDS and name not in _plugins:
        raise InputError("backend", name, "is a built-in backend's name")
    BACKENDS[name] = target
    INSTALL_HINT[name] = install_hint or f"install the package that provides {target.split(':')[0]}"
    _classes.pop(name, None)
    if name not in _plugins:
        _plugins.append(name)


def plugin_backends() -> list[str]:
    """The backends registered from outside the package."""
    _load_plugins()
    return list(_plugins)


def backend_names() -> list[str]:
    _load_plugins()
    return list(BACKENDS)


def get_backend_class(name: str):
    """The class of the named backend (importing its module, not its solver package)."""
    _load_plugins()
    if not isinstance(name, str) or name not in BACKENDS:
        raise InputError("solver", name, f"unknown; choose one of {', '.join(BACKENDS)}")
    if name not in _classes:
        module, cls = BACKENDS[name].split(":")
        _classes[name] = getattr(importlib.import_module(module), cls)
    return _classes[name]


def backend_classes() -> dict:
    _load_plugins()
    return {n: get_backend_class(n) for n in BACKENDS}


def get_backend(name: str):
    """An instance of the named backend; clear errors for unknown or uninstalled ones."""
    cls = get_backend_class(name)
    cls.require()
    return cls()


def available_backends(include_oracle: bool = False) -> list[str]:
    """The installed backends that ``--solver all`` runs: exact ones (the heuristics are asked by name)."""
    return [n for n, c in backend_classes().items()
            if c.available() and not c.heuristic and (include_oracle or n != "enumerate")]


def missing_backends() -> list[str]:
    """Backends whose solver package is not installed."""
    return [n for n, c in backend_classes().items() if not c.available()]
