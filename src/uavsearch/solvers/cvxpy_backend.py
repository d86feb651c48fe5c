"""CVXPY with Boolean variables, solved by one of its installed MILP solvers.

The inner solver is HiGHS if CVXPY can use it, else SCIP (``cvxpy_solver``
overrides).  CVXPY reports no best bound or node count for these solvers, so
``bound`` is the objective only when the solve is proved optimal and ``None``
otherwise; ``nodes`` is ``None``.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from .._highs import cvxpy_highs_options, quiet_stdout
from ..errors import InputError, SolverNotAvailable
from .base import SpecBackend, register
from .result import RawSolution, SolveOptions, Status, Termination, status_of

MILP_SOLVERS = ("HIGHS", "SCIP")
#: CVXPY status -> why it stopped
CVXPY_TERMINATION = {"optimal": Termination.OPTIMAL, "infeasible": Termination.INFEASIBLE,
                     "infeasible_inaccurate": Termination.INFEASIBLE, "user_limit": Termination.TIME_LIMIT,
                     "optimal_inaccurate": Termination.OTHER_LIMIT}


@register
class CvxpyBackend(SpecBackend):
    name = "cvxpy"
    package = "cvxpy"
    module = "cvxpy"
    supports = frozenset({"time_limit", "threads", "rel_gap", "verbose", "solver_options"})
    protected = {"time_limit": "time_limit", "threads": "threads", "mip_rel_gap": "gap", "scip_params": "gap",
                 "verbose": "verbose", "solver": "the MILP solver under CVXPY, chosen by uavsearch"}
    description = "CVXPY modelling layer over HiGHS or SCIP"

    def __init__(self, inner: str | None = None) -> None:
        self.inner = inner

    def _inner(self) -> str:
        import cvxpy as cp

        installed = set(cp.installed_solvers())
        if self.inner is not None:
            if self.inner not in MILP_SOLVERS:
                raise InputError("cvxpy_solver", self.inner, f"must be one of {', '.join(MILP_SOLVERS)}")
            if self.inner not in installed:
                raise SolverNotAvailable(f"cvxpy/{self.inner}", "highspy" if self.inner == "HIGHS" else "pyscipopt")
            return self.inner
        for s in MILP_SOLVERS:
            if s in installed:
                return s
        raise SolverNotAvailable("cvxpy", "highspy", "CVXPY has no MILP solver installed")

    def solve_spec(self, spec, options: SolveOptions) -> RawSolution:
        """With a time limit, in a forked child stopped from outside (:mod:`.child`): CVXPY's canonicalisation
        comes before the inner solver's clock starts and cannot be interrupted (dense-0 K = 12 `paper-corrected`:
        about 10 s before HiGHS's 10 s limit began)."""
        from ..native.parallel import can_fork

        inner = self._inner()
        if options.time_limit is None or not can_fork():
            return self._solve_here(spec, options, inner=inner)
        from .child import solve_in_child

        return solve_in_child("CVXPY", lambda sp, op, report: self._solve_here(sp, op, inner=inner), spec, options)

    def _solve_here(self, spec, options: SolveOptions, inner: str) -> RawSolution:
        import cvxpy as cp

        t0 = time.perf_counter()
        n = spec.num_vars
        binary = spec.integrality & (spec.col_lower >= 0) & (spec.col_upper <= 1)
        x = cp.Variable(n, boolean=True) if binary.all() else cp.Variable(n, integer=bool(spec.integrality.any()))
        A, lo, up = spec.A, spec.row_lower, spec.row_upper
        eq = np.isfinite(lo) & (lo == up)
        ge = np.isfinite(lo) & ~eq
        le = np.isfinite(up) & ~eq
        cons = []
        if eq.any():
            cons.append(A[eq] @ x == lo[eq])
        if le.any():
            cons.append(A[le] @ x <= up[le])
        if ge.any():
            cons.append(A[ge] @ x >= lo[ge])
        if not binary.all():
            cons += [x >= spec.col_lower, x <= spec.col_upper]
        sense = cp.Maximize if spec.sense == "max" else cp.Minimize
        prob = cp.Problem(sense(spec.objective @ x + spec.objective_offset), cons)
        opts: dict = {}
        if inner == "HIGHS":
            opts.update(mip_rel_gap=float(options.rel_gap), mip_abs_gap=1e-10)
            if options.time_limit is not None:
                opts["time_limit"] = float(options.time_limit)
        else:
            params = {"limits/gap": float(options.rel_gap), "limits/absgap": 1e-10}
            if options.time_limit is not None:
                params["limits/time"] = float(options.time_limit)
            opts["scip_params"] = params
        if inner == "HIGHS":
            # the process's scheduler reset, and the same HiGHS presolve bug as in the highs backend
            opts.update(cvxpy_highs_options(int(options.threads)))
        if inner == "HIGHS" and options.solver_options:
            # checked by HiGHS itself before the solve, as the highs backend does (CVXPY would fail mid-solve)
            import highspy

            from .._highs import new_highs

            probe = new_highs()
            for key, value in options.solver_options.items():
                if probe.setOptionValue(key, value) != highspy.HighsStatus.kOk:
                    raise InputError("solver_option", f"{key}={value}", "HiGHS (under CVXPY) does not accept this "
                                                                       "option or value")
        opts.update(options.solver_options)
        t1 = time.perf_counter()
        try:
            with quiet_stdout(not options.verbose), warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                prob.solve(solver=inner, verbose=bool(options.verbose), **opts)
        except cp.error.SolverError as exc:
            return RawSolution(Status.ERROR, None, None, None, t1 - t0, time.perf_counter() - t1, str(exc))
        note = "".join(f" ({w.message})" for w in caught)
        t2 = time.perf_counter()
        st = prob.status
        val = None if x.value is None else np.asarray(x.value, dtype=float)
        termination = CVXPY_TERMINATION.get(st, Termination.ERROR)
        if termination not in (Termination.OPTIMAL, Termination.INFEASIBLE) and val is not None \
                and spec.violation(val) > 1e-6:
            val = None   # CVXPY hands back values at a limit without saying whether they are an incumbent: check
        status = status_of(termination, val is not None)
        bound = float(prob.value) if status == Status.OPTIMAL else None
        stats = prob.solver_stats
        solver_seconds = min(stats.solve_time, t2 - t1) if stats and stats.solve_time else t2 - t1
        return RawSolution(
            # CVXPY's canonicalisation (the wall time of ``prob.solve`` not spent in the inner solver) is loading
            status=status, x=val, bound=bound, nodes=None, load_seconds=(t1 - t0) + (t2 - t1 - solver_seconds),
            solve_seconds=solver_seconds,
            message=f"cvxpy/{inner}: {st}{note}", solver_objective=float(prob.value) if val is not None else None,
            extra={"inner_solver": inner, "wall_seconds": t2 - t1}, termination=termination, raw_status=str(st),
        )
