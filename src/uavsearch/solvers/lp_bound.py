"""The root LP bound of a formulation: its LP relaxation solved by HiGHS."""

from __future__ import annotations

import time

import highspy

from .._highs import new_highs


def root_lp_bound(spec, time_limit: float | None = None) -> tuple[float | None, float]:
    """``(bound, seconds)``: the optimum of the LP relaxation (None if it was not solved).

    Solved in units of the map's mass (:meth:`BILPSpec.objective_scale`, as every MILP backend is): HiGHS's
    tolerances are absolute, and on a map of mass 1e-6 the unscaled ``flow`` LP ended 6 % below its optimum,
    under the integer optimum itself (``tests/test_walk_lp.py``).
    """
    t0 = time.perf_counter()
    scale = spec.objective_scale()
    lp = spec.scaled(scale).to_highs_lp()
    lp.integrality_ = [highspy.HighsVarType.kContinuous] * spec.num_vars
    h = new_highs()
    h.setOptionValue("solver", "ipm")  # the flow LPs stall the simplex method (see models/flow.py)
    if time_limit is not None:
        h.setOptionValue("time_limit", float(time_limit))
    h.passModel(lp)
    h.run()
    ok = h.getModelStatus() == highspy.HighsModelStatus.kOptimal
    value = float(h.getInfo().objective_function_value) / scale if ok else None
    return value, time.perf_counter() - t0


def root_gap(lp_bound: float | None, optimum: float | None) -> float | None:
    """Relative root gap ``(LP - opt) / opt``."""
    if lp_bound is None or optimum is None or optimum <= 0:
        return None
    return max(0.0, lp_bound - optimum) / optimum


__all__ = ["root_gap", "root_lp_bound"]
