"""The native branch and bound (:mod:`uavsearch.native`) as a registered backend: options in, a
:class:`SolveResult` out, statuses by how the search ended."""

from __future__ import annotations

from .. import validate
from ..defaults import MAX_K
from ..native.bounds import NEG
from ..native.search import search_problem
from ..problem.walk import make_walk
from .base import NativeBackend, register
from .result import PROOF_GAP, SolveOptions, SolveResult, Status, Termination


def native_outcome(search, finished: bool, found: bool, bound: float) -> tuple[Status, Termination, float]:
    """Status, termination and the bound to report (:meth:`~uavsearch.native.parallel.DepthFirstSearch.proved_bound`),
    by how the search ended (a time limit is never optimal)."""
    bound = search.proved_bound(finished, found, bound)
    if finished and not found:
        return Status.INFEASIBLE, Termination.INFEASIBLE, bound
    if finished and search.rel_gap <= PROOF_GAP:
        return Status.OPTIMAL, Termination.OPTIMAL, bound
    if finished:
        return Status.FEASIBLE, Termination.GAP_LIMIT, bound
    return (Status.FEASIBLE if found else Status.NO_SOLUTION), Termination.TIME_LIMIT, bound


@register
class BranchAndBoundBackend(NativeBackend):
    name = "bnb"
    package = "uavsearch"
    module = "numpy"
    teams = True

    def solve_team(self, team, options: SolveOptions, formulation: str | None = None) -> SolveResult:
        """The joint branch and bound of :mod:`uavsearch.native.team`; a team of one is searched by the single
        search itself (its prices, DP incumbents and beam)."""
        if len(team.members) == 1:
            return self.solve_problem(team.members[0], options, formulation)
        from .team import bnb_team

        return bnb_team(team, options, formulation)

    @classmethod
    def version(cls) -> str:
        from .. import __version__

        return f"uavsearch {__version__}"
    supports = frozenset({"time_limit", "rel_gap", "threads", "solver_options"})
    #: ``--solver-option KEY=VALUE`` of the native search: name -> check (uavsearch.validate), the same for
    #: the Python API and the command line
    OPTIONS = {
        "elementary_labels": lambda f, v: validate.from_text(validate.integer, v, f, 0, 4096),
        "elementary_words": lambda f, v: validate.from_text(validate.integer, v, f, 1, 16),
        "elementary_iterations": lambda f, v: validate.from_text(validate.integer, v, f, 1, 1000),
        "elementary_ng": lambda f, v: validate.from_text(validate.integer, v, f, 0, 64),
        "beam_width": lambda f, v: validate.from_text(validate.integer, v, f, 0, 100_000),
        "lagrangian_iterations": lambda f, v: validate.from_text(validate.integer, v, f, 0, 100_000),
        "price_depth": lambda f, v: validate.from_text(validate.integer, v, f, 0, MAX_K),
        "state_fixing": lambda f, v: validate.from_text(validate.boolean, v, f),
        "price_bands": lambda f, v: validate.from_text(validate.boolean, v, f),
    }
    description = "native branch and bound with a pairwise-overlap longest-path bound (exact)"

    @classmethod
    def warm_up(cls, groups=("fixed-wing", "rotary-wing")) -> float:
        """Load the compiled kernels of ``groups`` (:mod:`uavsearch.native.warmup`; numba's on-disk cache, well under
        a second in a fresh process; the first run after an install compiles them) that this process has not
        loaded yet; returns the seconds it took (0 when there was nothing to load).  On a terminal it says so
        first, since a compile takes tens of seconds with nothing else printed."""
        import sys

        from ..native import warmup

        if not warmup.pending(groups):
            return 0.0
        if sys.stderr.isatty():
            print("uavsearch: loading the native solver (compiled on the first run only)...", file=sys.stderr,
                  flush=True)
        return sum(warmup.warm_up(groups).values())

    def solve_problem(self, problem, options: SolveOptions, formulation: str | None = None) -> SolveResult:
        from ..native.warmup import groups_for

        extra_options = validate.options("solver_option", options.solver_options, self.OPTIONS)
        # the kernels are loaded (or compiled) before the clock starts, and reported apart
        kernel_seconds = type(self).warm_up(groups_for(problem, elementary=extra_options.get("elementary_labels", 0) > 0))
        run = search_problem(problem, options.time_limit, options.rel_gap, options.threads, **extra_options)
        full, problem, solver, finished, bound, fixing = run.full, run.problem, run.solver, run.finished, \
            run.bound, run.fixing
        walk = None
        if solver.best_path:
            walk = make_walk(problem, [k for k, _ in solver.best_path], [v for _, v in solver.best_path])
        status, termination, bound = native_outcome(solver, finished, walk is not None, bound)
        return SolveResult(
            solver=self.name, formulation=formulation, status=status,
            objective=solver.best_value if walk is not None else None, bound=float(bound) if bound > NEG else None,
            build_seconds=run.build_seconds, solve_seconds=run.solve_seconds, nodes=solver.nodes, walk=walk, size=None,
            solver_version=self.version(), termination=termination,
            message="search finished" if finished else "time limit reached",
            extra={"root_bound": float(solver.root_bound), **_elementary_extra(solver),
                   **({"state_fixing": solver.state_fixing_result} if solver.state_fixing_result else {}),
                   **({"price_bands": _bands_extra(solver.bands)} if solver.bands is not None and solver.bands.record
                      else {}),
                   **({"kernel_seconds": kernel_seconds} if kernel_seconds else {}), "plain_root_bound": float(solver.plain_root_bound),
                   "nodes_kept": problem.n, "nodes_before_fixing": full.n, **fixing,
                   "workers": options.threads, **({"worker_nodes": solver.worker_nodes}
                                                   if solver.worker_nodes else {})},
        )


def _bands_extra(bands) -> dict:
    """What the price bands' fit did (:mod:`uavsearch.native.bands`), for the result's ``extra``: its record and how
    many price vectors the search keeps."""
    return {**bands.record, "price_vectors": int(bands.lams.shape[0])}


def _elementary_extra(solver) -> dict:
    """What the element-memory DP did at the root, for the result's ``extra`` (empty when it was off)."""
    res = solver.elementary_result
    if res is None:
        return {}
    return {"elementary": {"bound": res.bound, "memory": int(res.memory.size), "iterations": res.iterations,
                           "labels": res.labels, "merges": res.merges, "seconds": res.seconds}}
