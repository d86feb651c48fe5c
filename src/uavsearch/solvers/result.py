"""One result type for every backend, and the options they share."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from enum import Enum

from ..errors import InputError


class Status(str, Enum):
    OPTIMAL = "optimal"            # proved optimal (within the relative gap asked for)
    FEASIBLE = "feasible"          # a limit was hit; the walk is the incumbent, the bound is what was proved
    INFEASIBLE = "infeasible"      # proved that no feasible walk exists
    NO_SOLUTION = "no_solution"    # a limit was hit before any walk was found
    ERROR = "error"                # the solver failed, or returned something that is not a feasible walk


@dataclass(frozen=True)
class SolveOptions:
    """Options every backend honours (``supports`` on a backend says which it can act on)."""

    time_limit: float | None = None
    threads: int = 1
    rel_gap: float = 1e-6
    seed: int = 0
    verbose: bool = False
    warm_start: object | None = None   # a Walk to offer as MIP start / hint

    def __post_init__(self) -> None:
        tl = self.time_limit
        if tl is not None and not (isinstance(tl, (int, float)) and math.isfinite(tl) and tl > 0):
            raise InputError("time_limit", tl, "must be a number of seconds > 0")
        if isinstance(self.threads, bool) or not isinstance(self.threads, int) or self.threads < 1:
            raise InputError("threads", self.threads, "must be an integer >= 1")
        if not (isinstance(self.rel_gap, (int, float)) and 0 <= self.rel_gap < 1):
            raise InputError("rel_gap", self.rel_gap, "must lie in [0, 1)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError("seed", self.seed, "must be a non-negative integer")


def relative_gap(objective: float | None, bound: float | None) -> float | None:
    """``(bound - objective) / max(|objective|, 1e-12)`` for a maximisation, never negative."""
    if objective is None or bound is None or not math.isfinite(bound):
        return None
    return max(0.0, bound - objective) / max(abs(objective), 1e-12)


@dataclass
class SolveResult:
    solver: str
    formulation: str | None
    status: Status
    objective: float | None        # coverage (planning probability of detection) of the returned walk
    bound: float | None            # proved upper bound on the optimum
    build_seconds: float
    solve_seconds: float
    nodes: int | None
    walk: object | None
    size: object | None            # ModelSize, or None for a native solver
    solver_version: str = ""
    message: str = ""
    warm_start_used: bool | None = None
    extra: dict = field(default_factory=dict)

    @property
    def gap(self) -> float | None:
        return relative_gap(self.objective, self.bound)

    @property
    def has_walk(self) -> bool:
        return self.walk is not None

    def to_dict(self) -> dict:
        return {
            "solver": self.solver, "solver_version": self.solver_version, "formulation": self.formulation,
            "status": self.status.value, "objective": self.objective, "bound": self.bound, "gap": self.gap,
            "build_seconds": self.build_seconds, "solve_seconds": self.solve_seconds, "nodes": self.nodes,
            "walk": self.walk.to_list() if self.walk is not None else None,
            "model_size": asdict(self.size) if self.size is not None else None,
            "message": self.message, "warm_start_used": self.warm_start_used, "extra": self.extra,
        }


@dataclass
class RawSolution:
    """What a spec backend hands back before decoding."""

    status: Status
    x: object | None            # numpy vector of the incumbent, or None
    bound: float | None
    nodes: int | None
    load_seconds: float         # copying the spec into the solver
    solve_seconds: float
    message: str = ""
    warm_start_used: bool | None = None
    solver_objective: float | None = None
    extra: dict = field(default_factory=dict)
