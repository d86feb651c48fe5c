"""CP-SAT (OR-Tools) on the spec, with the objective scaled to integers.

CP-SAT needs integer variables and coefficients.  Continuous columns that a
formulation marks ``implied_integer`` (integral whenever the binaries are, e.g.
flows and coverage indicators) are given to CP-SAT as integers.  The rows of every formulation here are
integral already; the rewards ``w_e`` are scaled by ``S = 2^p``, ``p`` chosen so
that the largest reward becomes about ``2^30``, and rounded.  The total rounding
error ``delta = sum_e |w_e - round(w_e S)/S|`` is computed exactly: the walk
CP-SAT returns as optimal is within ``delta`` of the true optimum (typically
below 1e-9), its objective is reported in the original units (recomputed from
the walk), and the reported bound is ``scaled_bound / S + delta``, so it stays a
valid bound.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import InputError
from .base import SpecBackend, register
from .result import RawSolution, SolveOptions, Termination, status_of

TARGET_MAX_COEFF = 2.0 ** 30


def objective_scale(weights: np.ndarray) -> float:
    wmax = float(np.max(np.abs(weights), initial=0.0))
    return 1.0 if wmax == 0 else 2.0 ** math.floor(math.log2(TARGET_MAX_COEFF / wmax))


#: CP-SAT status -> why it stopped (FEASIBLE and UNKNOWN: a limit was hit, with or without a solution)
CPSAT_TERMINATION = {"OPTIMAL": Termination.OPTIMAL, "FEASIBLE": Termination.TIME_LIMIT,
                     "INFEASIBLE": Termination.INFEASIBLE, "UNKNOWN": Termination.TIME_LIMIT,
                     "MODEL_INVALID": Termination.ERROR}


def integer_rows(spec, col_abs_max: np.ndarray):
    """``(A, lower, upper)`` with integer coefficients.

    Rows of the model must be integral already.  A fractional row of a ``cut`` family (a valid
    inequality such as the objective cutoff) is scaled by a power of two, rounded, and its bounds
    widened by the rounding error times the columns' ranges: the integer row is implied by the
    original one, so it may admit more points but never cuts off a feasible one.
    """
    A = spec.A.tocsr(copy=True)
    lower, upper = spec.row_lower.copy(), spec.row_upper.copy()
    cut = np.concatenate([np.full(f.rows, f.kind == "cut") for f in spec.families] or [np.zeros(0, bool)])
    frac_rows = np.unique(np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))[
        ~np.isclose(A.data, np.round(A.data), rtol=0, atol=1e-12)])
    if frac_rows.size and not cut[frac_rows].all():
        raise InputError("formulation", spec.formulation, "has fractional row coefficients; CP-SAT needs integers")
    A = A.astype(np.float64)
    for i in frac_rows:
        sl = slice(A.indptr[i], A.indptr[i + 1])
        a, cols = A.data[sl], A.indices[sl]
        s = objective_scale(a)
        ai = np.round(a * s)
        err = float((np.abs(a * s - ai) * col_abs_max[cols]).sum())
        A.data[sl] = ai
        lower[i] = lower[i] * s - err if np.isfinite(lower[i]) else lower[i]
        upper[i] = upper[i] * s + err if np.isfinite(upper[i]) else upper[i]
    return A, lower, upper


@register
class CpSatBackend(SpecBackend):
    name = "cpsat"
    package = "ortools"
    module = "ortools.sat.python.cp_model"
    supports = frozenset({"time_limit", "threads", "rel_gap", "seed", "verbose", "warm_start", "solver_options"})
    protected = {"max_time_in_seconds": "time_limit", "num_workers": "threads", "num_search_workers": "threads",
                 "relative_gap_limit": "gap", "random_seed": "solver_seed", "log_search_progress": "verbose",
                 "catch_sigint_signal": "Ctrl-C (CP-SAT's own handler can deadlock)"}
    description = "OR-Tools CP-SAT (Apache 2.0); objective scaled to integers"

    def solve_spec(self, spec, options: SolveOptions) -> RawSolution:
        from ortools.sat.python import cp_model

        t0 = time.perf_counter()
        lo = np.ceil(spec.col_lower - 1e-9).astype(np.int64)
        hi = np.floor(spec.col_upper + 1e-9).astype(np.int64)
        integral = spec.integrality | (spec.implied_integer if spec.implied_integer is not None else False)
        if not np.all(integral):
            raise InputError("formulation", spec.formulation, "has continuous variables; CP-SAT needs integers")
        A, row_lower, row_upper = integer_rows(spec, np.maximum(np.abs(lo), np.abs(hi)))
        model = cp_model.CpModel()
        proto = model.proto
        for a, b in zip(lo.tolist(), hi.tolist()):
            proto.variables.add().domain.extend([a, b])
        # Infinite row bounds become the row's own activity range.
        absrow = np.asarray(abs(A) @ np.maximum(np.abs(lo), np.abs(hi))).ravel()
        rlo = np.where(np.isfinite(row_lower), np.ceil(row_lower - 1e-9), -absrow).astype(np.int64)
        rhi = np.where(np.isfinite(row_upper), np.floor(row_upper + 1e-9), absrow).astype(np.int64)
        ip, ix, dv = A.indptr, A.indices, np.round(A.data).astype(np.int64)
        for i in range(A.shape[0]):
            lin = proto.constraints.add().linear
            lin.vars.extend(ix[ip[i]:ip[i + 1]].tolist())
            lin.coeffs.extend(dv[ip[i]:ip[i + 1]].tolist())
            lin.domain.extend([int(rlo[i]), int(rhi[i])])
        c = spec.objective
        S = objective_scale(c)
        ci = np.round(c * S).astype(np.int64)
        delta = float(np.abs(c - ci / S).sum())
        nzc = np.flatnonzero(ci)
        sign = 1 if spec.sense == "max" else -1
        proto.objective.vars.extend(nzc.tolist())
        proto.objective.coeffs.extend((-sign * ci[nzc]).tolist())
        proto.objective.scaling_factor = float(-sign)
        hint_ok = None
        if options.warm_start is not None:
            x0 = spec.encode(options.warm_start)
            proto.solution_hint.vars.extend(range(spec.num_vars))
            proto.solution_hint.values.extend(np.round(x0).astype(np.int64).tolist())
            hint_ok = spec.violation(x0) <= 1e-9
        solver = cp_model.CpSolver()
        p = solver.parameters
        p.num_workers = int(options.threads)
        p.random_seed = int(options.seed)
        p.relative_gap_limit = float(options.rel_gap)
        p.log_search_progress = bool(options.verbose)
        if options.time_limit is not None:
            p.max_time_in_seconds = float(options.time_limit)
        # settings a formulation asks of CP-SAT (measured, docs/solvers.md), then the caller's own
        for key, value in {**spec.meta.get("cpsat_parameters", {}), **options.solver_options}.items():
            try:
                setattr(p, key, value)
            except TypeError:
                raise InputError("solver_option", f"{key}={value}", f"CP-SAT's {key} takes a value of type "
                                 f"{type(getattr(p, key)).__name__}") from None
            except (AttributeError, ValueError) as exc:
                raise InputError("solver_option", f"{key}={value}", f"CP-SAT does not accept it ({exc})") from None
        # OR-Tools' own Ctrl-C handler logs from inside the signal handler; a Ctrl-C that lands while CP-SAT is in
        # malloc deadlocks the process for good (seen: main thread blocked in malloc's arena lock under
        # SigintHandler's LogMessage, in presolve). So it is off, and the search is stopped from Python instead.
        p.catch_sigint_signal = False
        t1 = time.perf_counter()
        st, interrupted = _solve_interruptibly(solver, model)
        t2 = time.perf_counter()
        has_x = st in (cp_model.OPTIMAL, cp_model.FEASIBLE)
        x = None
        if has_x:
            x = np.asarray(solver.response_proto.solution, dtype=float)
        termination = CPSAT_TERMINATION.get(solver.status_name(st), Termination.ERROR)
        if interrupted:
            termination = Termination.INTERRUPTED
        status = status_of(termination, has_x)
        bound = None
        if has_x:  # without a solution CP-SAT's bound field is not a bound of the maximisation
            b = solver.best_objective_bound
            if math.isfinite(b):
                bound = b / S + delta + float(spec.objective_offset)
        return RawSolution(
            status=status, x=x, bound=bound, nodes=int(solver.num_branches), load_seconds=t1 - t0,
            solve_seconds=t2 - t1, message=solver.status_name(st), warm_start_used=hint_ok,
            solver_objective=(solver.objective_value / S) if has_x else None,
            extra={"integer_scale": S, "rounding_error_bound": delta}, termination=termination,
            raw_status=solver.status_name(st),
        )


def _solve_interruptibly(solver, model):
    """``(status, interrupted)``: ``solver.solve(model)`` on a helper thread (CP-SAT releases the GIL while it
    searches), the calling thread polling in short sleeps so that a Ctrl-C reaches it; the Ctrl-C stops the search
    (``stop_search``), which then returns its incumbent as at a limit.  (Sleeps, not ``Thread.join``: a join
    interrupted by KeyboardInterrupt can mark a running thread as finished, CPython 3.11.)"""
    import threading

    out: dict = {}
    done = threading.Event()

    def run():
        try:
            out["status"] = solver.solve(model)
        except BaseException as exc:               # handed to the caller below
            out["error"] = exc
        finally:
            done.set()

    worker = threading.Thread(target=run, name="cp-sat", daemon=True)
    worker.start()
    interrupted = False
    while not done.is_set():
        try:
            time.sleep(0.05)
        except KeyboardInterrupt:
            interrupted = True
            solver.stop_search()
    worker.join()
    if "error" in out:
        raise out["error"]
    return out["status"], interrupted
