"""Backends: each declares what it supports; :mod:`.registry` finds them by name.

A *spec backend* compiles a :class:`~uavsearch.models.BILPSpec` into its
solver in one call and solves it.  A *native* backend works on the
:class:`~uavsearch.problem.SearchProblem` itself.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from abc import ABC, abstractmethod
from typing import ClassVar

from ..errors import SolverNotAvailable
from .result import RawSolution, SolveOptions, SolveResult


class Backend(ABC):
    name: ClassVar[str]
    package: ClassVar[str]              # what to pip install
    module: ClassVar[str]               # what to import
    native: ClassVar[bool] = False
    #: plans a team (:class:`~uavsearch.problem.team.TeamProblem`): a spec backend through the joint model, a native
    #: one by its ``solve_team``
    teams: ClassVar[bool] = False
    #: a heuristic: a plan, never a proof (left out of ``--solver all`` and of the conformance suite)
    heuristic: ClassVar[bool] = False
    supports: ClassVar[frozenset[str]] = frozenset({"time_limit", "threads", "rel_gap", "seed", "verbose"})
    #: the solver's own options that the package sets from :class:`SolveOptions` (option -> the field to use): a
    #: ``--solver-option`` may not change them, or a time limit, a gap or a thread count would stop being kept
    protected: ClassVar[dict[str, str]] = {}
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

    @classmethod
    def warm_up(cls) -> None:
        """Pay this process's one-off costs of a first solve (imports; compiled kernels) now, so that a benchmark
        does not charge them to whichever run comes first (the sweep calls it once per worker and backend)."""
        cls.require()


class SpecBackend(Backend):
    teams = True
    @abstractmethod
    def solve_spec(self, spec, options: SolveOptions) -> RawSolution: ...


class NativeBackend(Backend):
    native = True

    @abstractmethod
    def solve_problem(self, problem, options: SolveOptions, formulation: str | None = None) -> SolveResult: ...

    def solve_team(self, team, options: SolveOptions, formulation: str | None = None) -> SolveResult:
        """A team's plan (only where ``teams`` is declared)."""
        raise NotImplementedError


def register(cls: type[Backend]) -> type[Backend]:
    """Check that a backend class is the one :mod:`uavsearch.solvers.registry` names (no import-time side effect)."""
    from .registry import BACKENDS

    if cls.name not in BACKENDS or not BACKENDS[cls.name].endswith(f":{cls.__name__}"):
        raise TypeError(f"backend {cls.name!r} ({cls.__name__}) is missing from solvers.registry.BACKENDS")
    return cls
