"""Backends: each declares what it supports; the registry finds them by name.

A *spec backend* compiles a :class:`~uavsearch.models.BILPSpec` into its
solver in one call and solves it.  A *native* backend works on the
:class:`~uavsearch.problem.SearchProblem` itself.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from abc import ABC, abstractmethod
from typing import ClassVar

from ..errors import InputError, SolverNotAvailable
from .result import RawSolution, SolveOptions, SolveResult


class Backend(ABC):
    name: ClassVar[str]
    package: ClassVar[str]              # what to pip install
    module: ClassVar[str]               # what to import
    native: ClassVar[bool] = False
    supports: ClassVar[frozenset[str]] = frozenset({"time_limit", "threads", "rel_gap", "seed", "verbose"})
    description: ClassVar[str] = ""

    @classmethod
    def available(cls) -> bool:
        """Installed?  Found without importing (CVXPY, OR-Tools and SCIP take seconds to import);
        ``require`` imports, and reports a broken install, when the backend is used."""
        import importlib.util

        try:
            return importlib.util.find_spec(cls.module) is not None
        except (ImportError, ValueError):
            return False

    @classmethod
    def version(cls) -> str:
        try:
            return importlib.metadata.version(cls.package)
        except importlib.metadata.PackageNotFoundError:
            return "unknown"

    @classmethod
    def require(cls) -> None:
        try:
            importlib.import_module(cls.module)
        except Exception as exc:  # noqa: BLE001
            raise SolverNotAvailable(cls.name, cls.package, str(exc)) from None


class SpecBackend(Backend):
    @abstractmethod
    def solve_spec(self, spec, options: SolveOptions) -> RawSolution: ...


class NativeBackend(Backend):
    native = True

    @abstractmethod
    def solve_problem(self, problem, options: SolveOptions, formulation: str | None = None) -> SolveResult: ...


_REGISTRY: dict[str, type[Backend]] = {}
#: Listing order (tables, ``--solver all``), independent of import order.
ORDER = ("highs", "scip", "cpsat", "cvxpy", "bnb", "enumerate")


def _ordered(names):
    return sorted(names, key=lambda n: ORDER.index(n) if n in ORDER else len(ORDER))


def register(cls: type[Backend]) -> type[Backend]:
    _REGISTRY[cls.name] = cls
    return cls


def backend_names() -> list[str]:
    _load_all()
    return _ordered(_REGISTRY)


def get_backend(name: str) -> Backend:
    """An instance of the named backend; clear errors for unknown or uninstalled ones."""
    _load_all()
    if name not in _REGISTRY:
        raise InputError("solver", name, f"unknown; choose one of {', '.join(_REGISTRY)}")
    cls = _REGISTRY[name]
    cls.require()
    return cls()


def available_backends(include_oracle: bool = False) -> list[str]:
    _load_all()
    return _ordered(n for n, c in _REGISTRY.items() if c.available() and (include_oracle or n != "enumerate"))


def _load_all() -> None:
    # Importing the modules registers them, in this order; none imports its solver package at import time.
    from . import highs  # noqa: F401
    from . import scip  # noqa: F401
    from . import cpsat  # noqa: F401
    from . import cvxpy_backend  # noqa: F401
    from . import bnb  # noqa: F401
    from . import enumeration  # noqa: F401
