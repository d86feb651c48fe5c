"""A third-party backend for uavsearch in a few dozen lines: SciPy's ``milp`` (HiGHS inside) on the spec's arrays.

Installed, it registers itself through the entry point in ``pyproject.toml`` and is then one more ``--solver``:

    pip install ./examples/scipy_milp_backend
    uavsearch conformance --solver scipy-milp --quick        # every conformance case against enumeration
    uavsearch solve --instance dense -K 6 --solver scipy-milp
"""

from __future__ import annotations

import time

import numpy as np

from uavsearch.solvers.base import SpecBackend
from uavsearch.solvers.result import RawSolution, SolveOptions, Termination, status_of

#: scipy.optimize.milp's status -> why it stopped (its documented codes)
TERMINATION = {0: Termination.OPTIMAL, 1: Termination.TIME_LIMIT, 2: Termination.INFEASIBLE,
               3: Termination.ERROR, 4: Termination.ERROR}


class ScipyMilpBackend(SpecBackend):
    name = "scipy-milp"
    package = "scipy"
    module = "scipy.optimize"
    supports = frozenset({"time_limit", "rel_gap", "verbose"})
    description = "scipy.optimize.milp (HiGHS through SciPy), a plug-in backend (examples/scipy_milp_backend)"

    def solve_spec(self, spec, options: SolveOptions) -> RawSolution:
        from scipy.optimize import Bounds, LinearConstraint, milp

        t0 = time.perf_counter()
        sign = -1.0 if spec.sense == "max" else 1.0            # milp minimises
        constraints = [LinearConstraint(spec.A, spec.row_lower, spec.row_upper)] if spec.num_rows else []
        opts = {"disp": options.verbose, "mip_rel_gap": options.rel_gap}
        if options.time_limit is not None:
            opts["time_limit"] = options.time_limit
        t1 = time.perf_counter()
        res = milp(sign * spec.objective, integrality=np.asarray(spec.integrality, dtype=np.uint8),
                   bounds=Bounds(spec.col_lower, spec.col_upper), constraints=constraints, options=opts)
        t2 = time.perf_counter()
        termination = TERMINATION.get(res.status, Termination.ERROR)
        x = None if res.x is None else np.asarray(res.x)
        bound = getattr(res, "mip_dual_bound", None)
        bound = None if bound is None or not np.isfinite(bound) else sign * float(bound) + spec.objective_offset
        return RawSolution(status=status_of(termination, x is not None), x=x, bound=bound,
                           nodes=getattr(res, "mip_node_count", None), load_seconds=t1 - t0, solve_seconds=t2 - t1,
                           message=str(res.message), termination=termination, raw_status=str(res.status),
                           solver_objective=None if res.fun is None else sign * float(res.fun) + spec.objective_offset)
