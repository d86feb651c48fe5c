"""HiGHS through highspy: the whole model passed as one ``HighsLp``.

Solver bug worked around here: HiGHS 1.16.0's presolve rule "Enumeration"
(``presolve_rule_off`` bit 16) declares some feasible models of this package
infeasible (reproducer: tests/data/highs_enumeration_presolve_bug.mps, test
tests/test_solver_bugs.py).  The backend switches that one rule off, and should
HiGHS still answer "infeasible" it re-solves with presolve off, since every
problem built by :func:`~uavsearch.problem.build_problem` has a feasible walk.
"""

from __future__ import annotations

import time

import numpy as np

from .._highs import PRESOLVE_ENUMERATION_OFF, new_highs
from .._highs import run as run_highs
from ..errors import InputError
from .base import SpecBackend, register
from .result import RawSolution, SolveOptions, Termination, status_of


#: HiGHS model status (its own text) -> why it stopped
HIGHS_TERMINATION = {
    "Optimal": Termination.OPTIMAL, "Infeasible": Termination.INFEASIBLE,
    "Time limit reached": Termination.TIME_LIMIT, "Iteration limit reached": Termination.OTHER_LIMIT,
    "Solution limit reached": Termination.OTHER_LIMIT, "Objective bound": Termination.OTHER_LIMIT,
    "Objective target": Termination.OTHER_LIMIT, "Interrupted by user": Termination.INTERRUPTED,
    "Memory limit reached": Termination.OTHER_LIMIT,
}

def _known_feasible(spec) -> bool:
    structure = getattr(spec.problem, "structure", None)
    return bool(structure is not None and structure.has_walk)


@register
class HighsBackend(SpecBackend):
    name = "highs"
    package = "highspy"
    module = "highspy"
    supports = frozenset({"time_limit", "threads", "rel_gap", "seed", "verbose", "warm_start", "solver_options"})
    protected = {"time_limit": "time_limit", "threads": "threads", "mip_rel_gap": "gap", "mip_abs_gap": "gap",
                 "random_seed": "solver_seed", "output_flag": "verbose", "presolve_rule_off": "a known HiGHS bug"}
    description = "HiGHS MIP solver (MIT licence)"

    def solve_spec(self, spec, options: SolveOptions) -> RawSolution:
        from ..native.parallel import can_fork

        if options.time_limit is None or not can_fork():
            return _solve_here(spec, options)
        # HiGHS looks at the clock only between presolve rules: with a limit it runs in a child stopped from
        # outside at the limit plus a grace, streaming its incumbents and bounds so that none is lost (.child)
        from .child import solve_in_child

        return solve_in_child("HiGHS", _solve_here, spec, options)


def _stream(h, report) -> None:
    """Send HiGHS's improving incumbents and its dual bound to the parent as the MIP finds them."""

    def finite(v):
        v = float(v)
        return v if np.isfinite(v) else None

    def improving(e):
        d = e.data_out
        report("incumbent", np.array(d.mip_solution, dtype=float), finite(d.mip_dual_bound))

    def interrupt(e):
        report("bound", finite(e.data_out.mip_dual_bound))

    h.cbMipImprovingSolution.subscribe(improving)
    h.cbMipInterrupt.subscribe(interrupt)


def _solve_here(spec, options: SolveOptions, report=None) -> RawSolution:
    """The solve in this process; ``report`` (a child's reporter) is sent the incumbents and bounds as found."""
    import highspy

    t0 = time.perf_counter()
    h = new_highs(options.verbose, threads=int(options.threads))
    h.setOptionValue("mip_rel_gap", float(options.rel_gap))
    h.setOptionValue("mip_abs_gap", 1e-10)
    h.setOptionValue("random_seed", int(options.seed))
    h.setOptionValue("presolve_rule_off", PRESOLVE_ENUMERATION_OFF)
    if spec.meta.get("degenerate_lp"):
        h.setOptionValue("mip_lp_solver", "ipm")
    if options.time_limit is not None:
        h.setOptionValue("time_limit", float(options.time_limit))
    for key, value in options.solver_options.items():
        if h.setOptionValue(key, value) != highspy.HighsStatus.kOk:
            raise InputError("solver_option", f"{key}={value}", "HiGHS does not accept this option or value")
    h.passModel(spec.to_highs_lp())
    warm_used = None
    if options.warm_start is not None:
        sol = highspy.HighsSolution()
        sol.col_value = list(spec.encode(options.warm_start))
        sol.value_valid = True
        warm_used = h.setSolution(sol) == highspy.HighsStatus.kOk
    if report is not None:
        _stream(h, report)
    t1 = time.perf_counter()
    run_highs(h)
    message = ""
    if h.getModelStatus() == highspy.HighsModelStatus.kInfeasible and _known_feasible(spec):
        message = "HiGHS presolve claimed infeasibility of a feasible model; re-solved with presolve off. "
        h.setOptionValue("presolve", "off")
        if options.time_limit is not None:
            h.setOptionValue("time_limit", max(1e-3, float(options.time_limit) - (time.perf_counter() - t1)))
        h.clearSolver()
        run_highs(h)
    t2 = time.perf_counter()
    ms = h.getModelStatus()
    info = h.getInfo()
    has_x = info.primal_solution_status == 2  # kSolutionStatusFeasible
    x = np.array(h.getSolution().col_value) if has_x else None
    termination = HIGHS_TERMINATION.get(h.modelStatusToString(ms), Termination.ERROR)
    status = status_of(termination, has_x)
    bound = float(info.mip_dual_bound) if np.isfinite(info.mip_dual_bound) else None
    return RawSolution(
        status=status, x=x, bound=bound, nodes=int(info.mip_node_count), load_seconds=t1 - t0,
        solve_seconds=t2 - t1, message=message + h.modelStatusToString(ms), warm_start_used=warm_used,
        solver_objective=float(info.objective_function_value) if has_x else None,
        termination=termination, raw_status=h.modelStatusToString(ms),
    )
