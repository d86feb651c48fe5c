"""Gurobi, the paper's solver (Table 1), through gurobipy's matrix API: the same spec, compiled in one call.

``pip install "uavsearch[gurobi]"``.  The PyPI package runs without a licence file on models of at most
:data:`SIZE_LIMIT` variables and as many constraints (Gurobi's size-limited licence); a larger model without a
licence is refused before the solve with the sizes named, not reported as a solver failure.  With a licence
(``GRB_LICENSE_FILE``, a WLS licence, a token server) there is no limit; the result's ``extra`` says which
licence a run had.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import InputError, ModelTooLarge
from .base import SpecBackend, register
from .result import RawSolution, SolveOptions, Termination, status_of

#: Gurobi's size-limited licence (pip's gurobipy without a licence file): variables and constraints each
SIZE_LIMIT = 2000

#: Gurobi's optimisation status codes -> why it stopped (GRB.Status)
GUROBI_TERMINATION = {
    2: Termination.OPTIMAL,          # OPTIMAL
    3: Termination.INFEASIBLE,       # INFEASIBLE
    4: Termination.INFEASIBLE,       # INF_OR_UNBD (a BILP with finite bounds is never unbounded)
    5: Termination.ERROR,            # UNBOUNDED (impossible for a 0/1 model: a wrong model)
    6: Termination.OTHER_LIMIT,      # CUTOFF
    7: Termination.OTHER_LIMIT,      # ITERATION_LIMIT
    8: Termination.OTHER_LIMIT,      # NODE_LIMIT
    9: Termination.TIME_LIMIT,       # TIME_LIMIT
    10: Termination.OTHER_LIMIT,     # SOLUTION_LIMIT
    11: Termination.INTERRUPTED,     # INTERRUPTED
    12: Termination.ERROR,           # NUMERIC
    13: Termination.OTHER_LIMIT,     # SUBOPTIMAL
    15: Termination.OTHER_LIMIT,     # USER_OBJ_LIMIT
    16: Termination.OTHER_LIMIT,     # WORK_LIMIT
    17: Termination.OTHER_LIMIT,     # MEM_LIMIT
}


def licence_kind() -> str:
    """``"full"`` when Gurobi finds a licence, ``"size-limited"`` when it runs on pip's restricted one."""
    import gurobipy as gp

    try:
        with gp.Env(params={"OutputFlag": 0}) as env:
            return "size-limited" if env.getParam("LicenseID") in (0, None) else "full"
    except gp.GurobiError:
        return "size-limited"


@register
class GurobiBackend(SpecBackend):
    name = "gurobi"
    package = "gurobipy"
    module = "gurobipy"
    supports = frozenset({"time_limit", "threads", "rel_gap", "seed", "verbose", "warm_start", "solver_options"})
    protected = {"TimeLimit": "time_limit", "Threads": "threads", "MIPGap": "gap", "MIPGapAbs": "gap", "Seed": "solver_seed",
                 "OutputFlag": "verbose"}
    description = "Gurobi (commercial; pip's gurobipy solves models up to 2000 variables and rows without a licence)"

    def solve_spec(self, spec, options: SolveOptions) -> RawSolution:
        import gurobipy as gp
        from gurobipy import GRB

        t0 = time.perf_counter()
        kind = licence_kind()
        if kind == "size-limited" and (spec.num_vars > SIZE_LIMIT or spec.num_rows > SIZE_LIMIT):
            raise ModelTooLarge("gurobi", f"the model has {spec.num_vars} variables and {spec.num_rows} rows; without a "
                                          f"licence file Gurobi solves at most {SIZE_LIMIT} of each")
        env = gp.Env(empty=True)
        env.setParam("OutputFlag", 1 if options.verbose else 0)
        env.start()
        try:
            m = gp.Model(spec.name or "uavsearch", env=env)
            lb = np.asarray(spec.col_lower, dtype=np.float64)
            ub = np.asarray(spec.col_upper, dtype=np.float64)
            vtype = np.where(spec.integrality, GRB.INTEGER, GRB.CONTINUOUS)
            x = m.addMVar(spec.num_vars, lb=lb, ub=ub, vtype=vtype)
            A = spec.A.tocsr()
            lo, up = spec.row_lower, spec.row_upper
            both = np.isfinite(lo) & np.isfinite(up)
            eq = both & (lo == up)
            for sel, sense, rhs in ((eq, "=", lo), (np.isfinite(lo) & ~eq, ">", lo), (np.isfinite(up) & ~eq, "<", up)):
                rows = np.flatnonzero(sel)
                if rows.size:
                    sub = A[rows]
                    if sense == "=":
                        m.addMConstr(sub, x, "=", rhs[rows])
                    elif sense == ">":
                        m.addMConstr(sub, x, ">", rhs[rows])
                    else:
                        m.addMConstr(sub, x, "<", rhs[rows])
            m.setObjective(np.asarray(spec.objective, dtype=np.float64) @ x + float(spec.objective_offset),
                           GRB.MAXIMIZE if spec.sense == "max" else GRB.MINIMIZE)
            m.Params.MIPGap = float(options.rel_gap)
            m.Params.MIPGapAbs = 1e-10
            m.Params.Seed = int(options.seed)
            m.Params.Threads = int(options.threads)
            if options.time_limit is not None:
                m.Params.TimeLimit = float(options.time_limit)
            for key, value in options.solver_options.items():
                try:
                    m.setParam(key, value)
                except gp.GurobiError as exc:
                    raise InputError("solver_option", f"{key}={value}", f"Gurobi refuses it ({exc})") from None
            warm_used = None
            if options.warm_start is not None:
                x.Start = spec.encode(options.warm_start)
                warm_used = True
            t1 = time.perf_counter()
            m.optimize()
            t2 = time.perf_counter()
            code = int(m.Status)
            termination = GUROBI_TERMINATION.get(code, Termination.ERROR)
            has_x = m.SolCount > 0
            sol = np.asarray(x.X, dtype=np.float64) if has_x else None
            bound = float(m.ObjBound) if has_x or code == GRB.OPTIMAL else None
            if bound is not None and not np.isfinite(bound):
                bound = None
            status = status_of(termination, has_x)
            return RawSolution(status=status, x=sol, bound=bound, nodes=int(m.NodeCount), load_seconds=t1 - t0,
                               solve_seconds=t2 - t1, message=f"Gurobi status {code}", warm_start_used=warm_used,
                               solver_objective=float(m.ObjVal) if has_x else None, termination=termination,
                               raw_status=str(code), extra={"licence": kind})
        finally:
            env.dispose()
