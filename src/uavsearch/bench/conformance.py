"""The conformance suite for any backend: every standard case (:mod:`.cases`) against exhaustive enumeration.

As MathOptInterface's ``MOI.Test`` serves every JuMP solver wrapper, this serves every backend registered here --
the package's own and a third party's (entry point ``uavsearch.backends``).  For each (case, formulation) the
backend's result must

* be proved optimal (status ``optimal``, gap at most 1e-6), and equal the enumerated optimum to 1e-7 of the
  map's mass (the cases include maps of mass 1e-3 and 1e-6, so a solver's absolute tolerances show);
* fly a walk the formulation's kinematics allow, whose coverage, recomputed from the scenario by the oracle's own
  geometry, equals the reported objective;
* report a bound between the optimum and the optimum plus ten tolerances.

A case a backend cannot take here (a size-limited licence, a formulation it refuses) is *not covered*, and said
so with the reason: never a pass, never a failure.  ``uavsearch conformance --solver NAME`` prints the table and
exits 1 on any failure.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

#: tolerance of the optimum, relative to the map's mass
TOL = 1e-7


@dataclass(frozen=True)
class ConformanceRow:
    case: str
    formulation: str
    solver: str
    outcome: str                  # pass | FAIL | not covered
    reason: str
    status: str | None
    objective: float | None
    optimum: float
    seconds: float

    def to_dict(self) -> dict:
        return asdict(self)


def quick_cases():
    """One case per corner (platform x start) and the two maps of mass 1e-6."""
    from .cases import CASES

    corners, out = set(), []
    for c in CASES:
        if "scaled" in c.id:
            if "scaled1e-06" in c.id:
                out.append(c)
        elif (c.kind, c.start) not in corners:
            corners.add((c.kind, c.start))
            out.append(c)
    return out


def check(problem, result, optimum: float) -> str:
    """Why ``result`` does not conform (empty: it does); the walk is checked under ``problem.turns``."""
    from ..problem import check_walk
    from ..solvers import Status
    from ..solvers.enumeration import _Geometry

    tol = TOL * float(problem.scenario.prior.sum())
    if result.status != Status.OPTIMAL:
        return f"status {result.status.value}, not optimal ({result.message})"
    if result.objective is None or abs(result.objective - optimum) > tol:
        return f"objective {result.objective!r} is not the optimum {optimum!r}"
    broken = check_walk(problem, result.walk)
    if broken:
        return f"the walk breaks {broken[0]}"
    value = _Geometry(problem).value(list(zip(result.walk.steps, result.walk.nodes)))
    if abs(value - result.objective) > 1e-12 * float(problem.scenario.prior.sum()):
        return f"the walk covers {value!r}, not the reported {result.objective!r}"
    if result.bound is None or not optimum - tol <= result.bound <= optimum + 10 * tol:
        return f"bound {result.bound!r} is not within [{optimum - tol!r}, {optimum + 10 * tol!r}]"
    if result.gap is None or result.gap > 1e-6:
        return f"gap {result.gap!r} > 1e-6"
    return ""


def run(solver: str, formulations: list[str] | None = None, quick: bool = False, progress=None,
        case_ids: list[str] | None = None) -> list[ConformanceRow]:
    """Every (case, formulation) of ``solver``; ``formulations`` default: all of them for a MILP backend, the
    default one for a native solver (which reads only its turn rule); ``case_ids``: only these cases (of the quick
    set with ``quick``).  ``progress(i, n, row)`` after each."""
    from ..errors import InputError, ModelTooLarge, SolverNotAvailable
    from ..models.registry import DEFAULT_FORMULATION, FORMULATIONS, for_formulation
    from ..solvers import SolveOptions, get_backend_class, solve
    from ..solvers.enumeration import enumerate_optimum
    from .cases import CASES

    cls = get_backend_class(solver)
    cls.require()
    if formulations is None:
        formulations = [DEFAULT_FORMULATION] if cls.native else list(FORMULATIONS)
    for f in formulations:
        if f not in FORMULATIONS:
            raise InputError("formulation", f, f"unknown; choose one of {', '.join(FORMULATIONS)}")
    cases = quick_cases() if quick else CASES
    if case_ids:
        known = {c.id for c in cases}
        for cid in case_ids:
            if cid not in known:
                raise InputError("case", cid, f"unknown; the cases are {', '.join(sorted(known))}")
        cases = [c for c in cases if c.id in set(case_ids)]
    oracle: dict = {}
    rows: list[ConformanceRow] = []
    n = len(cases) * len(formulations)
    for c in cases:
        built = c.problem()
        for f in formulations:
            problem = for_formulation(built, f)          # the kinematics this formulation models
            if (c.id, problem.turns) not in oracle:
                oracle[c.id, problem.turns] = enumerate_optimum(problem)[0]
            best = oracle[c.id, problem.turns]
            t0 = time.perf_counter()
            try:
                r = solve(problem, solver, f, SolveOptions(rel_gap=0.0))
            except (ModelTooLarge, SolverNotAvailable) as exc:
                row = ConformanceRow(c.id, f, solver, "not covered", str(exc), None, None, best,
                                     time.perf_counter() - t0)
            except InputError as exc:         # a formulation the backend refuses (e.g. fractional rows for CP-SAT)
                row = ConformanceRow(c.id, f, solver, "not covered", str(exc), None, None, best,
                                     time.perf_counter() - t0)
            except Exception as exc:          # noqa: BLE001 - a crashing backend fails the case, it does not stop the run
                row = ConformanceRow(c.id, f, solver, "FAIL", f"raised {type(exc).__name__}: {exc}", None, None, best,
                                     time.perf_counter() - t0)
            else:
                why = check(problem, r, best)
                row = ConformanceRow(c.id, f, solver, "FAIL" if why else "pass", why, r.status.value, r.objective,
                                     best, time.perf_counter() - t0)
            rows.append(row)
            if progress is not None:
                progress(len(rows), n, row)
    return rows


def table(rows: list[ConformanceRow]) -> str:
    """A pass/fail table per formulation, then every failure and every case not covered with its reason."""
    from collections import Counter

    forms = list(dict.fromkeys(r.formulation for r in rows))
    out = ["| formulation | cases | pass | FAIL | not covered | seconds |", "|---|---:|---:|---:|---:|---:|"]
    for f in forms:
        rs = [r for r in rows if r.formulation == f]
        c = Counter(r.outcome for r in rs)
        out.append(f"| {f} | {len(rs)} | {c['pass']} | {c['FAIL']} | {c['not covered']} | "
                   f"{sum(r.seconds for r in rs):.1f} |")
    for r in rows:
        if r.outcome != "pass":
            out.append(f"{r.outcome}: {r.formulation} on {r.case}: {r.reason}")
    return "\n".join(out)


__all__ = ["ConformanceRow", "TOL", "check", "quick_cases", "run", "table"]
