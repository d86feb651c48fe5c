"""Cross-checking results of several backends or formulations on one instance."""

from __future__ import annotations

import sys
import time

from .result import SolveOptions, SolveResult, Status


def agreement_tolerance(value: float, rel_gap: float) -> float:
    return max(1e-9, 2 * rel_gap) * max(abs(value), 1e-12) + 1e-9


def disagreements(results: list[SolveResult], rel_gap: float) -> list[str]:
    """Messages for every pair of results that cannot both be right.

    Two proved optima of the same problem must be equal (within the gap asked
    for); no walk may beat a proved bound, and no backend may fail outright.
    The printed formulation ``paper`` admits back-flights, so it is a different
    problem and is compared only with itself.
    """
    from ..models.registry import DEFAULT_FORMULATION, get_formulation

    groups: dict = {}
    for r in results:     # results are comparable when their formulations model the same kinematics
        groups.setdefault(get_formulation(r.formulation or DEFAULT_FORMULATION).turns, []).append(r)
    if len(groups) > 1:
        return [m for group in groups.values() for m in disagreements(group, rel_gap)]
    msgs = []
    for r in results:
        if r.status == Status.ERROR:
            msgs.append(f"{r.solver}/{r.formulation}: error: {r.message}")
    optimal = [r for r in results if r.status == Status.OPTIMAL and r.objective is not None]
    if optimal:
        ref = max(optimal, key=lambda r: r.objective)
        for r in optimal:
            if ref.objective - r.objective > agreement_tolerance(ref.objective, rel_gap):
                msgs.append(f"{r.solver}/{r.formulation} optimum {r.objective:.10g} differs from "
                            f"{ref.solver}/{ref.formulation} {ref.objective:.10g}")
    for r in results:
        for s in results:
            if r.objective is not None and s.bound is not None and s is not r and s.status != Status.ERROR:
                if r.objective - s.bound > agreement_tolerance(r.objective, rel_gap):
                    msgs.append(f"{r.solver}/{r.formulation} walk {r.objective:.10g} beats the bound "
                                f"{s.bound:.10g} of {s.solver}/{s.formulation}")
    return msgs


def compare(problem, solvers: list[str], formulations: list[str], options: SolveOptions | None = None,
            root_lp: bool = False, progress: bool = False,
            without: tuple[str, ...] = ()) -> tuple[list[SolveResult], dict, dict]:
    """Solve one stage with every (formulation, backend) pair: ``(results, specs, root LP bounds)``.

    Each formulation's spec is built once and shared by its backends; a native backend, which
    ignores the formulation, runs once.  ``progress`` shows a bar on stderr.  ``without`` drops
    constraint families from every spec (teaching: see what the relaxed model flies); the walks are
    then checked with ``check="warn"``, so each result names the rules its walk breaks.
    """
    from tqdm import tqdm

    from ..models import build_spec
    from ..models.registry import build_budget
    from .api import solve
    from .lp_bound import root_lp_bound
    from .registry import get_backend_class

    from ..errors import ModelTooLarge, InputError

    from ..models.team import build_team_spec
    from ..problem.team import TeamProblem

    options = options or SolveOptions()
    team = isinstance(problem, TeamProblem)
    if without and team:
        raise InputError("without", ",".join(without), "drops rows of one aircraft's BILP; a team's model is not "
                                                          "offered without its families")
    if without and any(get_backend_class(s).native for s in solvers):
        raise InputError("without", ",".join(without), "drops rows of a BILP; choose MILP solvers (highs, scip, "
                                                          "cpsat, cvxpy), not the native ones")
    pairs = []
    for i, form in enumerate(formulations):
        for solver in solvers:
            if get_backend_class(solver).native and i > 0:
                continue
            pairs.append((form, solver))
    results, specs, roots, build_time = [], {}, {}, {}
    bar = tqdm(total=len(pairs), disable=not progress or len(pairs) < 2, unit="solve", desc="solve", leave=False)
    try:
        for form, solver in pairs:
            bar.set_postfix_str(f"{solver}/{form}")
            native = get_backend_class(solver).native
            if not native and form not in specs:
                t0 = time.perf_counter()
                # a formulation's own presolve keeps to its share of the limit, as in solve()
                specs[form] = (build_team_spec(problem, form) if team
                               else build_spec(problem, form, time_limit=build_budget(options.time_limit)))
                if without:
                    specs[form] = specs[form].without(*without)
                build_time[form] = time.perf_counter() - t0
                if root_lp:
                    roots[form] = root_lp_bound(specs[form], time_limit=options.time_limit)[0]
            try:
                r = solve(problem, solver, form, options, spec=None if native else specs[form],
                          check="warn" if without else "error", spent=0.0 if native else build_time[form])
            except ModelTooLarge as exc:
                if len(solvers) == 1:
                    raise
                # one backend of several cannot take this model here (a licence's size limit): said, not a failure
                print(f"uavsearch: note: {exc}; skipped", file=sys.stderr)
                bar.update()
                continue
            if not native:   # the shared spec's build (with any state fixing) belongs to every backend's time
                r.build_seconds += build_time[form]
                r.extra["spec_seconds"] = build_time[form]
            if not native and root_lp:
                r.extra["root_lp_bound"] = roots[form]
            results.append(r)
            bar.update()
    finally:
        bar.close()
    return results, specs, roots
