"""Plain-text and markdown tables of results."""

from __future__ import annotations

from .result import SolveResult


def _fmt(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def results_table(results: list[SolveResult]) -> str:
    """One row per result: why the solver stopped and what came back, beside the numbers."""
    head = ("| solver | formulation | status | stopped by | walk | objective | bound | gap | root bound | build s "
            "| solve s | nodes | vars | rows | nonzeros |")
    lines = [head, "|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in results:
        size = r.size
        root = r.extra.get("root_lp_bound", r.extra.get("root_bound"))
        lines.append(
            f"| {r.solver} | {r.formulation or '-'} | {r.status.value} | {r.termination.value} | {r.primal.value} | "
            f"{_fmt(r.objective, '.8f')} | {_fmt(r.bound, '.8f')} | {_fmt(r.gap, '.2e')} | {_fmt(root, '.6f')} | "
            f"{r.build_seconds:.3f} | {r.solve_seconds:.3f} | "
            f"{_fmt(r.nodes, 'd')} | {_fmt(size and size.variables, 'd')} | {_fmt(size and size.constraints, 'd')} | "
            f"{_fmt(size and size.nonzeros, 'd')} |"
        )
    return "\n".join(lines)
