"""Solving a team's stage: the joint BILP on any MILP backend, exhaustive enumeration, and the sequential heuristic.

* ``solve_team(team, "highs" | "scip" | "cpsat" | "cvxpy", formulation)``: the joint model of
  :mod:`uavsearch.models.team`, compiled like any spec, with the sequential plan as MIP start; the walks
  are checked (each aircraft's kinematics, separation) and the objective recomputed over the shared
  elements.
* ``solve_team(team, "enumerate")``: every combination of the members' walks (the oracle of the team
  conformance tests), scored from the scenario alone (cells or particles seen), independent of the spec.
* ``solve_team(team, "sequential")``: plan one aircraft at a time with the exact native solver on the map
  the ones before left (their elements weigh nothing, their (step, node) pairs are taken): a feasible
  team plan, the incumbent a joint solve can start from and the baseline whose gap the benchmark
  reports.  It is no proof: its status is ``feasible``.

* ``solve_team(team, "bnb")``: the native joint branch and bound of :mod:`uavsearch.native.team`
  (exact; the sequential plan is its first incumbent).
"""

from __future__ import annotations

import itertools
import time
from dataclasses import replace

import numpy as np

from ..defaults import DEFAULT_FORMULATION, MIN_SOLVER_SECONDS, PROOF_GAP, TEAM_ASCENT_SHARE, TEAM_MASTER_SHARE
from ..errors import InputError
from .base import NativeBackend, register
from .result import SolveOptions, SolveResult, Status, Termination, termination_of

#: refuse an enumeration of more walk combinations than this
MAX_COMBINATIONS = 20_000_000


def _result(solver: str, formulation: str | None, status: Status, objective, bound, walks, build_seconds: float = 0.0,
            solve_seconds: float = 0.0, nodes=None, message: str = "", size=None, extra=None,
            termination=None) -> SolveResult:
    """A team's result is a :class:`SolveResult` with one walk per aircraft (``walks``)."""
    return SolveResult(solver=solver, formulation=formulation, status=status, objective=objective, bound=bound,
                       build_seconds=build_seconds, solve_seconds=solve_seconds, nodes=nodes, walk=None, size=size,
                       message=message, extra=extra or {}, termination=termination, walks=walks)


def solve_team(team, solver: str = "highs", formulation: str = DEFAULT_FORMULATION,
               options: SolveOptions | None = None, spec=None, spent: float = 0.0) -> SolveResult:
    """A team's stage on ``solver``: what the backend declares in the registry (``teams``) decides how; a native
    backend plans it itself (``solve_team``), a spec backend solves the joint model (``spec``, when the caller built
    it already, in ``spent`` seconds).  Called by ``solve``; the time limit bounds the whole solve, as for one
    aircraft: the model's build and the sequential MIP start come off the solver's own limit."""
    from ..errors import UavsearchError
    from .registry import backend_classes, get_backend

    options = options or SolveOptions()
    backend = get_backend(solver)
    if not backend.teams:
        takes = ", ".join(n for n, c in backend_classes().items() if c.teams)
        raise InputError("solver", solver, f"plans single aircraft only; for a team use one of {takes}")
    from .api import enforce_supports, settle

    enforce_supports(backend, options)     # every backend: an option it cannot act on is refused, not ignored
    if backend.native:
        return backend.solve_team(team, options, formulation)
    from ..models.team import build_team_spec

    t0 = time.perf_counter()
    spec = spec if spec is not None else build_team_spec(team, formulation)
    seed_plan = None
    if options.warm_start is None and "warm_start" in backend.supports:
        # the sequential plan as MIP start (as the fixed formulations hand over their incumbent): a joint
        # solve stopped at its limit then returns at least the sequential plan, and says so
        seed_plan = sequential(team, formulation, None if options.time_limit is None
                               else max(0.5 * options.time_limit - max(float(spent), 0.0), MIN_SOLVER_SECONDS))
        if seed_plan.walks is not None:
            options = replace(options, warm_start=seed_plan.walks)
    t_spec = time.perf_counter() - t0
    if options.time_limit is not None:
        left = options.time_limit - t_spec - max(float(spent), 0.0)
        options = replace(options, time_limit=max(left, MIN_SOLVER_SECONDS))
    scale = spec.objective_scale()
    try:
        raw = backend.solve_spec(spec.scaled(scale), options)
    except UavsearchError:
        raise
    except Exception as exc:  # noqa: BLE001 - report, do not crash, on a solver's own failure (as for one aircraft)
        return _result(solver, formulation, Status.ERROR, None, None, None, t_spec, 0.0, None,
                       f"{type(exc).__name__}: {exc}", spec.size())
    bound = None if raw.bound is None else raw.bound / scale
    solver_objective = None if raw.solver_objective is None else raw.solver_objective / scale
    walks = objective = None
    status, message = raw.status, raw.message
    termination = raw.termination or termination_of(status)
    if raw.x is not None and status in (Status.OPTIMAL, Status.FEASIBLE):
        walks = spec.decode(raw.x)
        broken = team.check(walks)
        if broken:
            status, message, walks = Status.ERROR, "solver returned an infeasible team plan: " + "; ".join(broken), None
        else:
            objective = team.objective(walks)
    status, termination, bound, _ = settle(status, termination, objective, bound)
    extra = {"solver_objective": solver_objective, **({"objective_scale": scale} if scale != 1.0 else {})}
    if seed_plan is not None and seed_plan.objective is not None:
        extra |= {"mip_start": "sequential", "mip_start_objective": seed_plan.objective,
                 "warm_start_used": raw.warm_start_used}
    return _result(solver, formulation, status, objective, bound, walks, t_spec + raw.load_seconds,
                   raw.solve_seconds, raw.nodes, message, spec.size(), extra, termination=termination)


_SEARCH_MESSAGES = {Termination.INFEASIBLE: "search finished: no team plan", Termination.OPTIMAL: "search finished",
                    Termination.GAP_LIMIT: "search finished within the relative gap",
                    Termination.TIME_LIMIT: "time limit reached"}


def bnb_team(team, options: SolveOptions, formulation: str | None) -> SolveResult:
    """The joint branch and bound; statuses as the single-aircraft ``bnb`` (a time limit is never optimal)."""
    from .api import enforce_supports
    from .bnb import BranchAndBoundBackend, native_outcome
    from ..native.team import TeamBranchAndBound

    from ..native.warmup import groups_for

    enforce_supports(BranchAndBoundBackend(), options)
    if options.solver_options:
        raise InputError("solver_option", ",".join(options.solver_options), "the team search takes no solver options "
                                                                          "(they tune the single-aircraft search)")
    # the kernels are loaded (or compiled) before the clock starts, and reported apart
    kernel_seconds = BranchAndBoundBackend.warm_up([g for m in team.members for g in groups_for(m, team=True)])
    t0 = time.perf_counter()
    search = TeamBranchAndBound(team, time_limit=options.time_limit, rel_gap=options.rel_gap)
    # the first incumbent within half the limit, improved by the coordinate ascent within half of what is left
    # (each aircraft, then, from three aircraft on, each pair re-planned jointly); the search has the rest (the
    # limit bounds the whole solve)
    seed = sequential(team, formulation, None if options.time_limit is None else 0.5 * options.time_limit)
    ascended = None
    if seed.walks is not None:
        t_a = time.perf_counter()
        left = None if options.time_limit is None else TEAM_ASCENT_SHARE * (options.time_limit - (t_a - t0))
        walks, ascended = seed.walks, seed.objective
        for block in ASCENT_BLOCKS:
            rest = None if left is None else left - (time.perf_counter() - t_a)
            if rest is not None and rest <= MIN_SOLVER_SECONDS:   # the sequential plan may have used the limit up
                break
            walks, ascended, _ = ascent(team, walks, rest, block=block)
        search.offer(team.paths(walks))
    t1 = time.perf_counter()
    if options.time_limit is not None:
        # the search has all but the master's share of what is left; it gives it back when it finishes
        search.time_limit = max((options.time_limit - (t1 - t0)) * (1 - TEAM_MASTER_SHARE), MIN_SOLVER_SECONDS)
    finished, bound = search.solve(options.threads)
    master = None
    if not finished and search.best_paths is not None and options.time_limit is not None:
        left = options.time_limit - (time.perf_counter() - t0)
        if left > MIN_SOLVER_SECONDS:
            # stopped at its share: branch and price on the set-packing master over the members' walks (its
            # root is the master) certifies the best plan with the rest
            from ..native.team_bp import team_bp_bound

            master = team_bp_bound(team, time_limit=left, plan=search.best_paths)
    t2 = time.perf_counter()
    walks = None
    if search.best_paths is not None:
        walks = team.walks_of(search.best_paths)
    extra = {"root_bound": float(search.root_bound), "plain_root_bound": float(search.plain_root_bound),
             **({"kernel_seconds": kernel_seconds} if kernel_seconds else {}),
             "sequential_objective": seed.objective, "ascent_objective": ascended,
             "tail_recomputed": search.tail_recomputed,
             "workers": options.threads, **({"worker_nodes": search.worker_nodes}
                                            if search.worker_nodes else {})}
    status, termination, bound = native_outcome(search, finished, walks is not None, bound)
    message = _SEARCH_MESSAGES[termination]
    if master is not None:
        extra["team_bp"] = {**master.record(), "search_bound": float(bound)}
        if master.bound < bound:
            bound = master.bound
            message += "; bound by branch and price on the master over the members' walks"
            if bound <= search.best_value * (1 + PROOF_GAP) + search.eps:
                status, termination = Status.OPTIMAL, Termination.OPTIMAL
                message = "branch and price on the master over the members' walks proved the search's plan optimal"
    objective = None
    if walks is not None:
        broken = team.check(walks)
        if broken:
            return _result("bnb", formulation, Status.ERROR, None, None, None, t1 - t0, t2 - t1, search.nodes,
                              "the search built an infeasible team plan: " + "; ".join(broken), extra=extra)
        objective = team.objective(walks)
    return _result("bnb", formulation, status, objective, float(bound) if bound > -np.inf else None, walks,
                   t1 - t0, t2 - t1, search.nodes, message, extra=extra, termination=termination)


def sequential(team, formulation: str | None = None, time_limit: float | None = None) -> SolveResult:
    """One aircraft at a time, each optimal (bnb) on the residual map; separation by taking the pairs flown.
    ``formulation`` only names the turn rule (the members already fly it when ``solve`` calls).  ``time_limit``
    bounds the whole plan: each aircraft's bnb gets an equal share of what is left, and one stopped at its share
    flies its best walk (the plan says how many did, in ``extra["members_at_limit"]``)."""
    from ..problem.team import residual
    from .api import solve

    t0 = time.perf_counter()
    walks, covered, taken = [], np.empty(0, dtype=np.int64), []
    at_limit = 0
    for j, m in enumerate(team.members):
        try:
            p = residual(m, covered, taken if team.separation and team.same_lattice else [])
        except InputError as exc:
            # the earlier aircraft's walks block every walk of this one (separation): no sequential plan
            return _result("sequential", None, Status.NO_SOLUTION, None, None, None, 0.0,
                              time.perf_counter() - t0, message=f"aircraft {len(walks) + 1}: {exc.problem}")
        share = None
        if time_limit is not None:
            left = time_limit - (time.perf_counter() - t0)
            share = max(left / (len(team.members) - j), MIN_SOLVER_SECONDS)
        r = solve(p, "bnb", formulation or DEFAULT_FORMULATION, SolveOptions(time_limit=share))
        at_limit += r.termination == Termination.TIME_LIMIT
        if r.walk is None:
            return _result("sequential", None, Status.NO_SOLUTION, None, None, None, 0.0,
                              time.perf_counter() - t0, message=f"an aircraft found no walk: {r.message}")
        walks.append(r.walk)
        seen = team.covered(walks)
        covered = team.sources[seen]
        taken += [(w.k, w.node) for w in r.walk.waypoints]
    note = f"; {at_limit} of {len(walks)} aircraft stopped at their share of the time limit" if at_limit else ""
    return _result("sequential", None, Status.FEASIBLE, team.objective(walks), None, walks, 0.0,
                   time.perf_counter() - t0, message="one aircraft at a time (a heuristic: no bound)" + note,
                   termination=Termination.HEURISTIC, extra={"members_at_limit": at_limit} if time_limit else None)


#: rounds of :func:`ascent` at most (each re-plans every block of aircraft once)
ASCENT_ROUNDS = 4
#: the block sizes :func:`ascent` re-plans jointly: one aircraft (the single-aircraft bnb), or two (the team search)
ASCENT_BLOCKS = (1, 2)


def ascent(team, walks, time_limit: float | None = None, rounds: int = ASCENT_ROUNDS, block: int = 1):
    """Block coordinate ascent on a team plan: each block of ``block`` aircraft in turn (every aircraft, or every
    pair) is re-planned optimally on the map the others leave, keeping clear of their (step, node) pairs under
    separation, and the new walks are kept when the plan covers more, for rounds until none gains.  A block of one
    is the single-aircraft bnb; a pair is the team search (:class:`~uavsearch.native.team.TeamBranchAndBound`) on the
    two residual problems, started from their current walks.  Under ``time_limit`` every block's solve is given an
    equal share of what is left of the round (stopped at it, its best plan is kept).  Every plan it passes through is feasible and
    no worse than ``walks``; it stops after a round without gain, after ``rounds`` rounds, or at ``time_limit``.
    Returns ``(walks, value, rounds run)``: a heuristic, no bound (a local optimum: no block can do better alone)."""
    from .. import validate
    from ..defaults import MAX_TIME_LIMIT
    from ..problem.team import TeamProblem
    from ..problem.walk import Walk

    validate.instance("team", team, TeamProblem, "a TeamProblem (build_team)")
    walks = validate.sequence("walks", walks, lambda f, v: validate.instance(f, v, Walk, "a Walk"),
                              min_len=len(team.members), max_len=len(team.members))
    time_limit = validate.number("time_limit", time_limit, 0, MAX_TIME_LIMIT, lo_open=True, allow_none=True)
    rounds = validate.integer("rounds", rounds, 1, 1000)
    block = validate.integer("block", block, min(ASCENT_BLOCKS), max(ASCENT_BLOCKS))
    broken = team.check(walks)
    if broken:
        raise InputError("walks", broken[0], "the plan to improve must be feasible")
    t0 = time.perf_counter()
    walks = list(walks)
    best = team.objective(walks)
    done = 0
    n = len(team.members)
    if n <= block:
        return walks, best, 0                    # one block is the whole team: that is the joint solve's work
    blocks = list(itertools.combinations(range(n), block))
    for done in range(1, rounds + 1):  # noqa: B007 (reported)
        improved = False
        for b, ids in enumerate(blocks):
            left = None if time_limit is None else time_limit - (time.perf_counter() - t0)
            if left is not None and left <= MIN_SOLVER_SECONDS:
                return walks, best, done
            share = None if left is None else max(left / (len(blocks) - b), MIN_SOLVER_SECONDS)
            new = _replan(team, walks, ids, share)
            if new is None:
                continue
            cand = list(walks)
            for j, w in zip(ids, new):
                cand[j] = w
            value = team.objective(cand)
            if value > best * (1 + 1e-12) and not team.check(cand):
                walks, best, improved = cand, value, True
        if not improved:
            break
    return walks, best, done


def _replan(team, walks, ids: tuple, time_limit: float | None):
    """The best walks of the aircraft ``ids`` on the map the others leave (their (step, node) pairs taken under
    separation), from their current walks; ``None`` when the others leave one of them no walk."""
    from ..native.team import TeamBranchAndBound
    from ..problem.team import residual, team_of
    from .api import solve

    others = [None if j in ids else w for j, w in enumerate(walks)]
    taken = [(wp.k, wp.node) for o in others if o is not None for wp in o.waypoints] \
        if team.separation and team.same_lattice else []
    covered = team.sources[team.covered(others)]
    try:
        members = [residual(team.members[j], covered, taken) for j in ids]
    except InputError:
        return None                                # the others leave an aircraft no walk: keep the block's own
    if len(ids) == 1:
        r = solve(members[0], "bnb", DEFAULT_FORMULATION, SolveOptions(time_limit=time_limit))
        return None if r.walk is None else [r.walk]
    sub = team_of(members, team.separation)
    search = TeamBranchAndBound(sub, time_limit=time_limit)
    search.offer(sub.paths([walks[j] for j in ids]))
    search.solve()
    return sub.walks_of(search.best_paths)


def enumerate_team(team) -> SolveResult:
    """Every combination of walks, scored by what the scenario says each waypoint sees (cells or particles)."""
    from ..problem.walk import make_walk
    from .enumeration import _enumerate, _Geometry, walk_count_bound

    t0 = time.perf_counter()
    total = float(np.prod([walk_count_bound(m) for m in team.members]))
    if total > MAX_COMBINATIONS:
        raise InputError("K", team.K, f"team enumeration would visit up to {total:.3g} combinations "
                                      f"(limit {MAX_COMBINATIONS:.0e}); it is the oracle of small cases")
    sc = team.scenario
    weight = (sc.particles.weight if sc.particles is not None else sc.prior.ravel())
    universe: dict[int, int] = {}
    per_member = []
    for m in team.members:
        geo = _Geometry(m)
        walks, masks = [], []
        for w in _enumerate(m):
            ids = np.unique(np.concatenate([geo.seen(v, k) for k, v in w]))
            masks.append(ids)
            walks.append(list(w))
        per_member.append((walks, masks))
        for ids in masks:
            for i in ids:
                universe.setdefault(int(i), len(universe))
    E = len(universe)
    wvec = np.array([weight[i] for i in universe]) if E else np.zeros(0)
    bits = []
    for walks, masks in per_member:
        B = np.zeros((len(walks), E), dtype=bool)
        for j, ids in enumerate(masks):
            B[j, [universe[int(i)] for i in ids]] = True
        bits.append(B)
    sep = team.separation and team.same_lattice
    # (step, node) occupancy of every walk, as 0/1 rows over the pairs any walk uses (separation)
    keys: dict = {}
    for walks, _ in per_member:
        for w in walks:
            for kv in w:
                keys.setdefault(kv, len(keys))
    occ = []
    for walks, _ in per_member:
        O = np.zeros((len(walks), len(keys)), dtype=bool)
        for j, w in enumerate(walks):
            O[j, [keys[kv] for kv in w]] = True
        occ.append(O)
    # every combination of the first n-1 members; the last member's walks at once (vectorised)
    last_bits, last_occ = bits[-1].astype(np.float64), occ[-1].astype(np.float64)
    best, best_combo, count = -1.0, None, 0
    for combo in itertools.product(*[range(len(w)) for w, _ in per_member[:-1]]):
        cover = np.zeros(E, dtype=bool)
        used = np.zeros(len(keys), dtype=bool)
        clash = False
        for j, c in enumerate(combo):
            if sep and (used & occ[j][c]).any():
                clash = True
                break
            cover |= bits[j][c]
            used |= occ[j][c]
        count += bits[-1].shape[0]
        if clash:
            continue
        # value of (combo, each last walk): the prefix's cover plus what the last walk adds
        rest = np.where(cover, 0.0, wvec)
        values = float(wvec[cover].sum()) + last_bits @ rest
        if sep:
            values = np.where(last_occ @ used.astype(np.float64) > 0, -1.0, values)
        j = int(np.argmax(values))
        if values[j] > best:
            best, best_combo = float(values[j]), combo + (j,)
    if best_combo is None:
        return _result("enumerate", None, Status.INFEASIBLE, None, None, None, solve_seconds=time.perf_counter() - t0)
    walks = []
    for m, (ws, _), c in zip(team.members, per_member, best_combo):
        path = ws[c]
        walks.append(make_walk(m, [k for k, _ in path], [m.index_of(v) for _, v in path]))
    return _result("enumerate", None, Status.OPTIMAL, best, best, walks, solve_seconds=time.perf_counter() - t0,
                      nodes=count, message=f"{count} combinations")


@register
class SequentialBackend(NativeBackend):
    """The sequential team heuristic as a registered backend: a plan, never a proof (termination ``heuristic``).
    A single aircraft is a team of one: its plan is bnb's walk, still reported as a heuristic's."""

    name = "sequential"
    package = "uavsearch"
    module = "numpy"
    teams = True
    heuristic = True
    supports = frozenset({"time_limit"})
    description = "one aircraft at a time, each by bnb on the map the earlier ones left (a heuristic: no bound)"

    @classmethod
    def version(cls) -> str:
        from .. import __version__

        return f"uavsearch {__version__}"

    def solve_team(self, team, options: SolveOptions, formulation: str | None = None) -> SolveResult:
        return sequential(team, formulation, options.time_limit)

    def solve_problem(self, problem, options: SolveOptions, formulation: str | None = None) -> SolveResult:
        from ..problem.team import team_of
        from .api import enforce_supports

        enforce_supports(self, options)
        return sequential(team_of([problem]), formulation, options.time_limit)   # one walk in ``walks`` is ``walk``

