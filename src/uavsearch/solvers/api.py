"""``solve``: problem -> formulation -> backend -> one :class:`SolveResult`."""

from __future__ import annotations

import time
from dataclasses import replace

from ..errors import InputError, UavsearchError
from ..models.registry import DEFAULT_FORMULATION, FORMULATIONS, build_spec, formulation_turns
from ..problem.walk import check_walk, make_walk
from .base import get_backend
from .result import SolveOptions, SolveResult, Status


def solve(problem, solver: str = "highs", formulation: str = DEFAULT_FORMULATION,
          options: SolveOptions | None = None, spec=None) -> SolveResult:
    """Solve one planning stage.

    The returned objective is the coverage of the returned walk, recomputed from
    the spec (so a scaled or loose solver objective never leaks out); the walk
    is checked against the kinematics the formulation models, and a walk that
    fails the check turns the result into ``Status.ERROR``.

    >>> from uavsearch.scenario import scattered_instance
    >>> from uavsearch.problem import build_problem
    >>> r = solve(build_problem(scattered_instance(1), K=3), "highs")
    >>> r.status.value, len(r.walk)
    ('optimal', 3)
    """
    options = options or SolveOptions()
    if formulation not in FORMULATIONS:
        raise InputError("formulation", formulation, f"unknown; choose one of {', '.join(FORMULATIONS)}")
    backend = get_backend(solver)
    if backend.native:
        return backend.solve_problem(problem, options, formulation)
    t0 = time.perf_counter()
    spec = spec if spec is not None else build_spec(problem, formulation)
    t_spec = time.perf_counter() - t0
    if options.warm_start is None and spec.meta.get("incumbent_path"):
        # A formulation that fixed states against an incumbent hands the same walk to the solver as MIP start.
        path = spec.meta["incumbent_path"]
        options = replace(options, warm_start=make_walk(problem, [k for k, _ in path], [v for _, v in path]))
    size = spec.size()
    version = backend.version()
    try:
        raw = backend.solve_spec(spec, options)
    except UavsearchError:
        raise
    except Exception as exc:  # noqa: BLE001 - report, do not crash, on a solver's own failure
        return SolveResult(solver, formulation, Status.ERROR, None, None, t_spec, 0.0, None, None, size,
                           version, f"{type(exc).__name__}: {exc}")
    walk = objective = None
    status, message = raw.status, raw.message
    if raw.x is not None and status in (Status.OPTIMAL, Status.FEASIBLE):
        walk = spec.decode(raw.x)
        problems = check_walk(problem, walk, formulation_turns(formulation)) if len(walk) else ["empty walk"]
        if problems:
            status, message = Status.ERROR, "solver returned an infeasible walk: " + "; ".join(problems)
            walk = None
        else:
            objective = spec.objective_value(spec.encode(walk))
    if status == Status.INFEASIBLE and problem.structure.has_walk:
        # build_problem proved a feasible walk exists: an "infeasible" verdict is a solver bug.
        status, message = Status.ERROR, f"solver claims infeasibility of a feasible model ({message})"
    bound = raw.bound
    if status == Status.OPTIMAL and bound is None:
        bound = objective
    if walk is None and status == Status.NO_SOLUTION:
        # Anytime: a limit without an incumbent still returns a walk (the warm start, else greedy).
        from .bnb import greedy_walk

        fallback = options.warm_start if options.warm_start is not None else greedy_walk(problem)
        if fallback is not None:
            walk, status = fallback, Status.FEASIBLE
            objective = spec.objective_value(spec.encode(walk))
            message += "; no incumbent at the limit: returned the " + (
                "warm start" if options.warm_start is not None else "greedy walk")
    return SolveResult(
        solver=solver, formulation=formulation, status=status, objective=objective, bound=bound,
        build_seconds=t_spec + raw.load_seconds, solve_seconds=raw.solve_seconds, nodes=raw.nodes, walk=walk,
        size=size, solver_version=version, message=message, warm_start_used=raw.warm_start_used,
        extra={**raw.extra, "solver_objective": raw.solver_objective, "spec_seconds": t_spec},
    )
