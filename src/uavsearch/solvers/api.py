"""``solve``: problem -> formulation -> backend -> one :class:`SolveResult`."""

from __future__ import annotations

import time
from dataclasses import replace

from ..errors import InputError, UavsearchError
from .. import validate
from ..models.registry import (DEFAULT_FORMULATION, FORMULATIONS, build_budget, build_spec, for_formulation,
                               get_formulation)
from ..problem.walk import check_walk, make_walk, walk_objective
from ..defaults import MIN_SOLVER_SECONDS
from .registry import get_backend
from .result import PROOF_GAP, Primal, SolveOptions, SolveResult, Status, Termination, relative_gap, termination_of


def enforce_supports(backend, options: SolveOptions) -> None:
    """Refuse an option the backend cannot act on instead of ignoring it (its ``supports`` says which)."""
    import os

    sup = backend.supports
    cores = os.cpu_count() or 1
    if options.threads > cores:
        raise InputError("threads", options.threads, f"exceeds the {cores} cores of this machine (HiGHS aborts)")
    if options.threads > 1 and "threads" not in sup:
        raise InputError("threads", options.threads, f"{backend.name} runs on one thread; use --threads 1")
    if options.solver_options and "solver_options" not in sup:
        raise InputError("solver_option", ",".join(options.solver_options), f"{backend.name} takes no solver options")
    import math

    kept = {k.lower(): field for k, field in backend.protected.items()}      # solver option names, any case
    for key, value in options.solver_options.items():
        protected = kept.get(key.lower()) if isinstance(key, str) else None
        if protected is not None:
            raise InputError("solver_option", f"{key}={value}", f"is set by uavsearch from --{protected.replace('_', '-')}"
                             if protected.isidentifier() else f"is kept by uavsearch ({protected})")
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError("solver_option", f"{key}={value}", "must be a finite number")
    if options.seed and "seed" not in sup:
        raise InputError("solver_seed", options.seed, f"{backend.name} has no random seed to set")
    if options.time_limit is not None and "time_limit" not in sup:
        raise InputError("time_limit", options.time_limit, f"{backend.name} cannot stop at a time limit")


def settle(status: Status, termination: Termination, objective: float | None, bound: float | None,
           proof: bool = True) -> tuple[Status, Termination, float | None, bool]:
    """The last word on a MILP backend's answer, for one aircraft or a team: ``(status, termination, bound,
    proved)``.

    * a bound below the exact value of the returned plan is a tolerance artefact of the solver (it
      evaluated its incumbent with 1e-6-fractional ``z_e``): the plan proves the optimum is at least its value;
    * "optimal" at a gap above ``PROOF_GAP`` (the looser gap the caller asked for) is a good plan and a bound,
      not a proof: ``feasible`` with termination ``gap_limit``; ``proof=False`` (a changed model) skips this;
    * an interrupted solve raises KeyboardInterrupt: SCIP and CP-SAT catch Ctrl-C themselves, this passes it on.
    """
    if objective is not None and (bound is None and status == Status.OPTIMAL or bound is not None and bound < objective):
        bound = objective
    proved = False
    if status == Status.OPTIMAL and proof:
        gap = relative_gap(objective, bound)
        if gap is not None and gap > PROOF_GAP:
            status, termination = Status.FEASIBLE, Termination.GAP_LIMIT
        else:
            proved = True
    if termination == Termination.INTERRUPTED:
        raise KeyboardInterrupt
    return status, termination, bound, proved


def solve(problem, solver: str = "bnb", formulation: str = DEFAULT_FORMULATION,
          options: SolveOptions | None = None, spec=None, check: str = "error", spent: float = 0.0) -> SolveResult:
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

    ``problem`` may be a team (:func:`uavsearch.problem.team.build_team`): the result is the same type, with one
    walk per aircraft in ``walks``; ``solver`` is then any MILP backend, ``bnb``, ``sequential`` or ``enumerate``.
    """
    from ..problem.team import TeamProblem
    from ..problem.problem import SearchProblem

    if options is not None and not isinstance(options, SolveOptions):
        raise InputError("options", type(options).__name__, "must be a SolveOptions (e.g. SolveOptions(time_limit=5))")
    options = options or SolveOptions()
    get_formulation(formulation)
    backend = get_backend(solver)
    spent = validate.number("spent", spent, 0)
    if not isinstance(problem, (SearchProblem, TeamProblem)):
        raise InputError("problem", type(problem).__name__, "must be a SearchProblem (build_problem) or a team "
                                                            "(build_team)")
    # the kinematics the formulation models travel on the problem from here (every backend reads problem.turns)
    problem = for_formulation(problem, formulation)
    if isinstance(problem, TeamProblem):
        from .team import solve_team

        return solve_team(problem, solver, formulation, options, spec=spec, spent=spent)
    enforce_supports(backend, options)
    if backend.native:
        return backend.solve_problem(problem, options, formulation)
    kernels = FORMULATIONS[formulation].kernels if spec is None else ()
    kernel_seconds = 0.0
    if kernels:
        # a fixing formulation's compiled DP is loaded (on a fresh install, compiled) before its build is timed
        from ..native.warmup import warm_up

        kernel_seconds = sum(warm_up(kernels).values())
    t0 = time.perf_counter()
    spec = spec if spec is not None else build_spec(problem, formulation,
                                                    time_limit=build_budget(options.time_limit, spent))
    t_spec = time.perf_counter() - t0
    if options.time_limit is not None:
        # the time limit bounds the whole solve: what the model's build (and any shared build, ``spent``) took
        # comes off the solver's own limit
        left = options.time_limit - t_spec - max(float(spent), 0.0)
        options = replace(options, time_limit=max(left, MIN_SOLVER_SECONDS))
    if options.warm_start is None and spec.meta.get("incumbent_path"):
        # A formulation that fixed states against an incumbent hands the same walk to the solver as MIP start.
        path = spec.meta["incumbent_path"]
        options = replace(options, warm_start=make_walk(problem, [k for k, _ in path], [v for _, v in path]))
    size = spec.size()
    version = backend.version()
    scale = spec.objective_scale()
    try:
        raw = backend.solve_spec(spec.scaled(scale), options)
        if scale != 1.0:
            # undo the objective scaling: bounds and objectives back in probability units
            raw.bound = None if raw.bound is None else raw.bound / scale
            raw.solver_objective = None if raw.solver_objective is None else raw.solver_objective / scale
            raw.extra = {**raw.extra, "objective_scale": scale}
    except UavsearchError:
        raise
    except Exception as exc:  # noqa: BLE001 - report, do not crash, on a solver's own failure
        return SolveResult(solver, formulation, Status.ERROR, None, None, t_spec, 0.0, None, None, size,
                           version, f"{type(exc).__name__}: {exc}")
    if check not in ("error", "warn"):
        raise InputError("check", check, "must be 'error' or 'warn'")
    walk = objective = None
    extra_rules: list[str] = []
    status, message = raw.status, raw.message
    termination = raw.termination or termination_of(status)
    primal = Primal.NONE
    if raw.x is not None and status in (Status.OPTIMAL, Status.FEASIBLE):
        walk = spec.decode(raw.x)
        problems = check_walk(problem, walk) if len(walk) else ["empty walk"]
        if problems and check == "warn":
            # a changed model (spec.without(...)): show its walk and name the rules it breaks
            objective = walk_objective(problem, walk)
            primal = Primal.INCUMBENT
            message = f"{message}; the walk breaks: " + "; ".join(problems)
            extra_rules = problems
        elif problems:
            status, message = Status.ERROR, "solver returned an infeasible walk: " + "; ".join(problems)
            termination, walk = Termination.ERROR, None
        else:
            objective = spec.objective_value(spec.encode(walk))
            primal = Primal.INCUMBENT
    if status == Status.INFEASIBLE and problem.structure.has_walk:
        # build_problem proved a feasible walk exists: an "infeasible" verdict is a solver bug.
        status, message = Status.ERROR, f"solver claims infeasibility of a feasible model ({message})"
        termination = Termination.ERROR
    status, termination, bound, proved = settle(status, termination, objective, raw.bound, not extra_rules)
    if proved:
        primal = Primal.OPTIMUM
    if walk is None and status == Status.NO_SOLUTION:
        # Anytime: a limit without an incumbent still returns a walk (the warm start, else greedy),
        # marked as a fallback: it is not the solver's.
        from ..native.search import greedy_walk

        fallback = options.warm_start if options.warm_start is not None else greedy_walk(problem)
        if fallback is not None:
            walk, status, primal = fallback, Status.FEASIBLE, Primal.FALLBACK
            objective = spec.objective_value(spec.encode(walk))
            message += "; no incumbent at the limit: returned the " + (
                "warm start" if options.warm_start is not None else "greedy walk") + " (fallback, not the solver's)"
    return SolveResult(
        solver=solver, formulation=formulation, status=status, objective=objective, bound=bound,
        build_seconds=t_spec + raw.load_seconds, solve_seconds=raw.solve_seconds, nodes=raw.nodes, walk=walk,
        size=size, solver_version=version, message=message, warm_start_used=raw.warm_start_used,
        extra={**raw.extra, "solver_objective": raw.solver_objective, "spec_seconds": t_spec,
               **({"fixing": spec.meta["fixing"]} if "fixing" in spec.meta else {}),
               **({"kernel_seconds": kernel_seconds} if kernel_seconds else {}),
               **({"broken_rules": extra_rules} if extra_rules else {})},
        termination=termination, primal=primal, raw_status=raw.raw_status or raw.message,
    )
