"""SCIP through PySCIPOpt.

PySCIPOpt's matrix API takes dense arrays only, so the whole model is copied
in one call the way SCIP reads it natively: the spec is written to an MPS file
(by HiGHS's writer, columns named ``c<j>``) and read by ``readProblem``.

A time limit is a promise about wall time, and SCIP does not look at the clock in every phase: on the
default model of dense K = 10 its exhaustive presolve round ran 56 s past a 10 s limit.  With a time limit
the solve therefore runs in a forked child process that the caller stops from outside at the limit plus a
grace of ``max(4 s, 4 %)`` (:mod:`.child`); a child stopped that way returns no solution (``primal`` is then the
fallback walk, never passed off as SCIP's) and the result says so (``extra["stopped_from_outside"]``).
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np

from .._highs import new_highs
from ..errors import InputError
from .base import SpecBackend, register
from .result import RawSolution, SolveOptions, Termination, status_of


#: SCIP status -> why it stopped
SCIP_TERMINATION = {
    "optimal": Termination.OPTIMAL, "gaplimit": Termination.GAP_LIMIT, "infeasible": Termination.INFEASIBLE,
    "timelimit": Termination.TIME_LIMIT, "userinterrupt": Termination.INTERRUPTED,
    **{s: Termination.OTHER_LIMIT for s in ("nodelimit", "totalnodelimit", "stallnodelimit", "memlimit", "sollimit",
                                            "bestsollimit", "restartlimit", "primallimit", "duallimit")},
}


@register
class ScipBackend(SpecBackend):
    name = "scip"
    package = "pyscipopt"
    module = "pyscipopt"
    supports = frozenset({"time_limit", "rel_gap", "seed", "verbose", "warm_start", "solver_options"})
    protected = {"limits/time": "time_limit", "timing/clocktype": "time_limit", "limits/gap": "gap",
                 "limits/absgap": "gap", "randomization/randomseedshift": "solver_seed"}
    description = "SCIP Optimization Suite (Apache 2.0)"

    def solve_spec(self, spec, options: SolveOptions) -> RawSolution:
        from ..native.parallel import can_fork

        if options.time_limit is None or not can_fork():
            return _solve_here(spec, options)
        from .child import solve_in_child

        return solve_in_child("SCIP", _solve_here, spec, options)


def _solve_here(spec, options: SolveOptions, report=None) -> RawSolution:
    """The solve in this process (``report``: the child's reporter, unused: SCIP's incumbents are not streamed)."""
    import pyscipopt

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="uavsearch-scip-") as tmp:
        path = os.path.join(tmp, "model.mps")
        h = new_highs()
        h.passModel(spec.to_highs_lp(names=False))
        h.writeModel(path)
        m = pyscipopt.Model()
        if not options.verbose:
            m.hideOutput()
        m.readProblem(path)
    if m.getObjectiveSense() != ("maximize" if spec.sense == "max" else "minimize"):
        m.setObjective(m.getObjective(), sense="maximize" if spec.sense == "max" else "minimize")
    cols = {v.name: v for v in m.getVars()}
    ordered = [cols[f"c{j}"] for j in range(spec.num_vars)]
    m.setParam("limits/gap", float(options.rel_gap))
    m.setParam("limits/absgap", 1e-10)
    m.setParam("randomization/randomseedshift", int(options.seed))
    if options.time_limit is not None:
        # wall-clock time (SCIP counts CPU time by default, which a loaded machine stretches in wall time)
        m.setParam("timing/clocktype", 2)
        m.setParam("limits/time", max(1e-3, float(options.time_limit) - (time.perf_counter() - t0)))
    from .._highs import quiet_stderr

    for key, value in options.solver_options.items():
        try:
            with quiet_stderr():              # SCIP's own "[scip_param.c] ERROR" line: the refusal says it once
                m.setParam(key, value)
        except (KeyError, LookupError, ValueError, TypeError) as exc:
            raise InputError("solver_option", f"{key}={value}", f"SCIP does not accept it ({exc})") from None
    warm_used = None
    if options.warm_start is not None:
        x0 = spec.encode(options.warm_start)
        sol = m.createSol()
        for var, val in zip(ordered, x0):
            m.setSolVal(sol, var, float(val))
        warm_used = bool(m.addSol(sol, free=True))
    t1 = time.perf_counter()
    m.optimize()
    t2 = time.perf_counter()
    st = m.getStatus()
    has_x = m.getNSols() > 0
    x = None
    if has_x:
        best = m.getBestSol()
        x = np.array([best[v] for v in ordered])
    termination = SCIP_TERMINATION.get(st, Termination.ERROR)
    status = status_of(termination, has_x)
    bound = m.getDualbound()
    return RawSolution(
        status=status, x=x, bound=None if m.isInfinity(abs(bound)) else float(bound), nodes=int(m.getNNodes()),
        load_seconds=t1 - t0, solve_seconds=t2 - t1, message=st, warm_start_used=warm_used,
        solver_objective=float(m.getObjVal()) if has_x else None, termination=termination, raw_status=st,
    )
