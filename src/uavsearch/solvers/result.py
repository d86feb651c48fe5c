"""One result type for every backend, and the options they share."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from enum import Enum

from .. import validate
from ..defaults import MAX_TIME_LIMIT, PROOF_GAP  # noqa: F401 (PROOF_GAP: re-exported)
from ..errors import InputError


class Status(str, Enum):
    OPTIMAL = "optimal"            # proved optimal (within the relative gap asked for)
    FEASIBLE = "feasible"          # a limit was hit; the walk is the incumbent, the bound is what was proved
    INFEASIBLE = "infeasible"      # proved that no feasible walk exists
    NO_SOLUTION = "no_solution"    # a limit was hit before any walk was found
    ERROR = "error"                # the solver failed, or returned something that is not a feasible walk


class Termination(str, Enum):
    """Why the solver stopped (JuMP's termination_status, Pyomo's termination_condition)."""

    OPTIMAL = "optimal"            # search finished: the optimum is proved (gap <= PROOF_GAP)
    GAP_LIMIT = "gap_limit"        # stopped at the relative gap asked for (> PROOF_GAP): not a proof
    TIME_LIMIT = "time_limit"
    OTHER_LIMIT = "other_limit"    # node, iteration, solution or memory limit
    INTERRUPTED = "interrupted"    # Ctrl-C or a callback
    HEURISTIC = "heuristic"        # a heuristic ran to its end: a plan, no proof (the sequential team plan)
    INFEASIBLE = "infeasible"
    ERROR = "error"


class Primal(str, Enum):
    """What came back (JuMP's primal_status, Pyomo's solution_status)."""

    OPTIMUM = "proved_optimum"     # the walk is a proved optimum
    INCUMBENT = "solver_incumbent"  # the solver's own best walk, not proved
    FALLBACK = "fallback"          # not the solver's: the warm start or the greedy walk
    NONE = "none"




def termination_of(status: Status) -> Termination:
    """Why a solver stopped, for a backend that reports only the one-word status (a limit otherwise)."""
    return {Status.OPTIMAL: Termination.OPTIMAL, Status.INFEASIBLE: Termination.INFEASIBLE,
            Status.ERROR: Termination.ERROR}.get(status, Termination.TIME_LIMIT)


def status_of(termination: Termination, has_x: bool) -> Status:
    """The one-word status of the tables, from why the solver stopped and whether a walk came back."""
    if termination == Termination.OPTIMAL:
        return Status.OPTIMAL if has_x else Status.ERROR
    if termination == Termination.INFEASIBLE:
        return Status.INFEASIBLE
    if termination == Termination.ERROR:
        return Status.ERROR
    return Status.FEASIBLE if has_x else Status.NO_SOLUTION


@dataclass(frozen=True)
class SolveOptions:
    """Options every backend honours (``supports`` on a backend says which it can act on)."""

    time_limit: float | None = None
    threads: int = 1
    rel_gap: float = 1e-6
    seed: int = 0
    verbose: bool = False
    warm_start: object | None = None   # a Walk to offer as MIP start / hint
    solver_options: dict = field(default_factory=dict)   # passed to the solver as they are (KEY=VALUE)

    def __post_init__(self) -> None:
        # validation at the boundary (uavsearch.validate): NumPy scalars accepted, bools refused, plain types kept
        set_ = object.__setattr__
        set_(self, "time_limit", validate.number("time_limit", self.time_limit, 0, MAX_TIME_LIMIT, lo_open=True,
                                                 allow_none=True))
        set_(self, "threads", validate.integer("threads", self.threads, 1, 256))
        set_(self, "rel_gap", validate.number("rel_gap", self.rel_gap, 0, 1, hi_open=True))
        set_(self, "seed", validate.integer("seed", self.seed, 0, 2 ** 31 - 1))
        set_(self, "verbose", validate.boolean("verbose", self.verbose))
        if not isinstance(self.solver_options, dict):
            raise InputError("solver_options", self.solver_options, "must be a dict of option -> value")
        from ..problem.walk import Walk

        if isinstance(self.warm_start, (list, tuple)):          # a team's: one walk per aircraft
            validate.sequence("warm_start", self.warm_start, lambda f, v: validate.instance(f, v, Walk, "a Walk"))
        else:
            validate.instance("warm_start", self.warm_start, Walk, "a Walk (a solve's result.walk) or None",
                              allow_none=True)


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
    termination: Termination | None = None
    primal: Primal | None = None
    raw_status: str = ""
    #: one walk per aircraft (a single aircraft is a team of one: ``walks == [walk]``)
    walks: list | None = None

    def __post_init__(self) -> None:
        if self.walks is None and self.walk is not None:
            self.walks = [self.walk]
        elif self.walks is not None and self.walk is None and len(self.walks) == 1:
            self.walk = self.walks[0]
        if self.termination is None:
            self.termination = termination_of(self.status)
        if self.primal is None:
            self.primal = (Primal.NONE if not self.walks else
                           Primal.OPTIMUM if self.status == Status.OPTIMAL else Primal.INCUMBENT)

    @property
    def aircraft(self) -> int | None:
        """How many aircraft the walks are for (``None`` without walks)."""
        return None if not self.walks else len(self.walks)

    @property
    def gap(self) -> float | None:
        return relative_gap(self.objective, self.bound)

    @property
    def has_walk(self) -> bool:
        return bool(self.walks)

    def to_dict(self) -> dict:
        """One JSON object for one aircraft and for a team: ``walks`` always, and ``walk`` as well unless the
        result is a team's of several aircraft (so the single-aircraft JSON of earlier versions still reads)."""
        team = self.walks is not None and len(self.walks) > 1
        return {
            "solver": self.solver, "solver_version": self.solver_version, "formulation": self.formulation,
            "status": self.status.value, "objective": self.objective, "bound": self.bound, "gap": self.gap,
            "build_seconds": self.build_seconds, "solve_seconds": self.solve_seconds, "nodes": self.nodes,
            **({} if team else {"walk": self.walk.to_list() if self.walk is not None else None}),
            "walks": None if self.walks is None else [w.to_list() for w in self.walks],
            "model_size": asdict(self.size) if self.size is not None else None,
            "message": self.message, "warm_start_used": self.warm_start_used, "extra": self.extra,
            "termination": self.termination.value, "primal": self.primal.value, "raw_status": self.raw_status,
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
    termination: Termination | None = None
    raw_status: str = ""
