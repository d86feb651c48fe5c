"""Cross-checking results of several backends or formulations on one instance."""

from __future__ import annotations

from .solvers.result import SolveResult, Status


def agreement_tolerance(value: float, rel_gap: float) -> float:
    return max(1e-9, 2 * rel_gap) * max(abs(value), 1e-12) + 1e-9


def disagreements(results: list[SolveResult], rel_gap: float) -> list[str]:
    """Messages for every pair of results that cannot both be right.

    Two proved optima of the same problem must be equal (within the gap asked
    for); no walk may beat a proved bound, and no backend may fail outright.
    The printed formulation ``paper`` admits back-flights, so it is a different
    problem and is compared only with itself.
    """
    from .models.registry import formulation_turns

    groups: dict = {}
    for r in results:
        groups.setdefault(formulation_turns(r.formulation or "paper-corrected"), []).append(r)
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
