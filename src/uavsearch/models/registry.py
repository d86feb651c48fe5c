"""Formulations by name: each turns a problem into a :class:`BILPSpec`.

A formulation declares what it needs: ``needs_incumbent`` ones (bound-based
state fixing) take an ``incumbent`` argument (``"auto"`` by default, a walk,
or refuse ``None``) and count the fixing in their build time.
"""

from __future__ import annotations

from ..defaults import DEFAULT_FORMULATION

from dataclasses import dataclass
from collections.abc import Callable

from ..errors import InputError
from ..problem.kinematics import FIXED_WING_TURNS, PRINTED_14_TURNS
from ..problem.problem import SearchProblem
from .fixing import state_fixing, with_cutoff
from .flow import build_flow
from .paper import build_paper
from .spec import BILPSpec


@dataclass(frozen=True)
class Formulation:
    name: str
    build: Callable[..., BILPSpec]      # build(problem) or build(problem, incumbent)
    description: str
    needs_incumbent: bool = False
    turns: tuple[int, ...] = FIXED_WING_TURNS
    #: the native kernel groups its build runs (:mod:`uavsearch.native.warmup`): loaded before the build is timed
    kernels: tuple[str, ...] = ()
    #: the build takes ``time_limit=`` (seconds it may take; None: no limit), and keeps to it
    timed: bool = False


def _flow_fixed(problem: SearchProblem, incumbent="auto") -> BILPSpec:
    keep, info = state_fixing(problem, incumbent)
    return with_cutoff(build_flow(problem, entry_coverage=True, keep=keep, name="flow-fixed"), info)


def _flow_fixed_elementary(problem: SearchProblem, incumbent="auto") -> BILPSpec:
    keep, info = state_fixing(problem, incumbent, elementary=True)
    return with_cutoff(build_flow(problem, entry_coverage=True, keep=keep, name="flow-fixed-elementary"), info)


def _flow_fixed_bidirectional(problem: SearchProblem, incumbent="auto", time_limit: float | None = None) -> BILPSpec:
    keep, info = state_fixing(problem, incumbent, method="bidirectional", time_limit=time_limit)
    return with_cutoff(build_flow(problem, entry_coverage=True, keep=keep, name="flow-fixed-bidirectional"), info)


def _paper_fixed(problem: SearchProblem, incumbent="auto") -> BILPSpec:
    keep, info = state_fixing(problem, incumbent)
    Hs = problem.structure.headings_per_node
    nodes = keep.reshape(problem.K, problem.n, Hs).any(axis=2)
    return with_cutoff(build_paper(problem, corrected=True, reduced=True, keep_nodes=nodes, name="paper-fixed"),
                       info)


_DP = ("fixed-wing", "rotary-wing")          # the longest-path DP of the fixing's through-state bounds
_ALL = (
    Formulation("paper-corrected", lambda p: build_paper(p, corrected=True),
                "eqs. (9)-(18) with the closed neighbourhood in (14): no back-flight (default)"),
    Formulation("paper", lambda p: build_paper(p, corrected=False),
                "eqs. (9)-(18) exactly as printed: (14) with a_vv = 0 admits v -> w -> v", turns=PRINTED_14_TURNS),
    Formulation("paper-reduced", lambda p: build_paper(p, corrected=True, reduced=True),
                "paper-corrected with sparse (13), pruned (node, time) pairs and merged elements"),
    Formulation("flow", lambda p: build_flow(p, entry_coverage=True),
                "line-graph flow, pruned states, merged elements, coverage by entries (tightest LP)"),
    Formulation("flow-occupancy", lambda p: build_flow(p, entry_coverage=False),
                "line-graph flow with the paper's per-visit coverage row (10)"),
    Formulation("flow-fixed", _flow_fixed,
                "flow with bound-based state fixing against an incumbent and an objective cutoff (presolve)",
                needs_incumbent=True, kernels=_DP),
    Formulation("flow-fixed-elementary", _flow_fixed_elementary,
                "flow-fixed whose state fixing also uses the element-memory DP (each remembered element paid once)",
                needs_incumbent=True, kernels=(*_DP, "elementary")),
    Formulation("flow-fixed-bidirectional", _flow_fixed_bidirectional,
                "flow-fixed on bnb's root prices and incumbent, fixed by the element-memory DP from both ends "
                "(each pair: its best prefix and suffix labels joined)",
                needs_incumbent=True, kernels=(*_DP, "elementary", "bidirectional"), timed=True),
    Formulation("paper-fixed", _paper_fixed,
                "paper-reduced with bound-based fixing of (node, time) pairs and an objective cutoff (presolve)",
                needs_incumbent=True, kernels=_DP),
)
#: name -> :class:`Formulation` (iterates as ``(builder, description)``)
FORMULATIONS: dict[str, Formulation] = {f.name: f for f in _ALL}

#: the entry-point group of third-party formulations: each entry point loads a :class:`Formulation` (or a callable
#: returning one), e.g. ``[project.entry-points."uavsearch.formulations"] my-flow = "mypkg.model:MY_FLOW"``
ENTRY_POINT_GROUP = "uavsearch.formulations"


def register_formulation(f: Formulation) -> Formulation:
    """Add a formulation under its name (what an entry point does); a built-in name cannot be taken."""
    if not isinstance(f, Formulation):
        raise InputError("formulation", f, "must be a uavsearch.models.registry.Formulation")
    if f.name in {g.name for g in _ALL}:
        raise InputError("formulation", f.name, "is a built-in formulation's name")
    FORMULATIONS[f.name] = f
    return f


def _load_plugins() -> None:
    import warnings
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            obj = ep.load()
            register_formulation(obj() if callable(obj) and not isinstance(obj, Formulation) else obj)
        except Exception as exc:  # noqa: BLE001 - a broken plug-in is named, and the package still works
            warnings.warn(f"uavsearch: the plug-in formulation {ep.name!r} ({ep.value}) is not registered: {exc}",
                          stacklevel=2)


_load_plugins()


def get_formulation(name: str) -> Formulation:
    if not isinstance(name, str) or name not in FORMULATIONS:
        raise InputError("formulation", name, f"unknown; choose one of {', '.join(FORMULATIONS)}")
    return FORMULATIONS[name]


def for_formulation(problem, name: str):
    """``problem`` (one aircraft or a team) under the turn rule the formulation ``name`` models.

    The printed ``paper`` formulation admits 180-degree turns; the others Fig. 1's three.  ``solve`` and
    ``build_spec`` ask this once; from there the kinematics travel on the problem (``problem.turns``), and
    no solver, bound or check looks at a formulation's name."""
    return problem.with_turns(get_formulation(name).turns)


def build_budget(time_limit: float | None, spent: float = 0.0) -> float | None:
    """The seconds a timed formulation's build may take within a solve's ``time_limit`` (``spent`` of it already
    gone): :data:`~uavsearch.defaults.FIXING_SHARE` of what is left; None without a limit."""
    from ..defaults import FIXING_SHARE

    return None if time_limit is None else FIXING_SHARE * max(time_limit - float(spent), 0.0)


def build_spec(problem: SearchProblem, formulation: str = DEFAULT_FORMULATION, incumbent="auto",
               time_limit: float | None = None) -> BILPSpec:
    """The spec of ``formulation``; ``incumbent`` is used (and required) only by formulations that fix by bound,
    ``time_limit`` (seconds the build may take) only by those that keep to one (``Formulation.timed``)."""
    from .. import validate

    validate.instance("problem", problem, SearchProblem, "a SearchProblem (build_problem)")
    f = get_formulation(formulation)
    problem = for_formulation(problem, formulation)
    timed = {"time_limit": time_limit} if f.timed and time_limit is not None else {}
    if f.needs_incumbent:
        return f.build(problem, incumbent, **timed)
    return f.build(problem, **timed)
