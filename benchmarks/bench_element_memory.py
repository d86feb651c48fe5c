"""Issue 24's cases: the element-memory bounds (counting each element once), where they are used, and the teams.

Each case records what the issue asks of it in ``extra_info``: the bound and its gap above the optimum (or the
best walk or plan known), the memory size, the DSSR rounds, the labels and merges of the last DP, the nodes, the
pairs a fixing keeps and the final gap, beside the seconds pytest-benchmark times.

    pytest benchmarks/bench_element_memory.py --benchmark-only --benchmark-json=element-memory.json
    UAVSEARCH_BENCH_SMOKE=1 pytest benchmarks/bench_element_memory.py --benchmark-only     # CI smoke mode

The ablation of the root bound (``test_element_memory_root``) runs each variant on the same root: bnb's
Lagrangian prices after its 100 subgradient steps and its first incumbent, on the paper's graph after node fixing.

- ``pairwise-priced``: bnb's own root bound, the relaxation every exact method of the package started from;
- ``memory-dssr-64`` / ``memory-dssr-256``: the backward element-memory DP (:mod:`uavsearch.native.elementary`),
  64 or 256 labels per state, its memory grown by DSSR;
- ``memory-static``: the same DP with DSSR off: one DP with the memory fixed to the heaviest elements it can hold;
- ``memory-ng4``: DSSR with ng-sets of 4 lattice moves;
- ``both-ends-dssr``: the DP from both ends (:mod:`uavsearch.native.bidirectional`), DSSR on, as the
  ``flow-fixed-bidirectional`` fixing runs it;
- ``both-ends-static``: the DP from both ends with DSSR off (the heaviest elements remembered, one round).

Subset-row cuts are not among the variants: they are not built (docs/solvers.md, "Teams: branch and price").
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from conftest import grid
from uavsearch.problem import build_problem
from uavsearch.scenario import Platform, dense_instance, scattered_instance
from uavsearch.solvers import SolveOptions, available_backends, solve

TIME_LIMIT = float(os.environ.get("UAVSEARCH_BENCH_TIME_LIMIT", "60"))
LABELS, WORDS, ROUNDS = 256, 4, 40          # the fixing's settings (models/fixing.py::BIDIRECTIONAL_FIXING)
KIND = grid("dense", "scattered")


def _root(cache, K):
    """bnb's root on dense-0 (smoke: scattered-3) after node fixing, and the optimum bnb proves there."""
    from uavsearch.native.search import BranchAndBound, fix_nodes, search_problem

    key = ("element-memory-root", K)
    if key not in cache:
        sc = dense_instance(0) if KIND == "dense" else scattered_instance(3)
        full = build_problem(sc, K, dilated=False)
        run = search_problem(full)
        assert run.finished
        p, _ = fix_nodes(full)
        s = BranchAndBound(p)
        s.prepare()
        cache[key] = (p, s, run.solver.best_value)
    return cache[key]


def _heaviest(s, capacity):
    return np.argsort(-s.w, kind="stable")[:capacity].astype(np.int64)


VARIANTS = ["pairwise-priced", "memory-dssr-64", "memory-dssr-256", "memory-static", "memory-ng4", "both-ends-dssr",
            "both-ends-static"]


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("K", grid([12, 14], [5]))
def test_element_memory_root(benchmark, problem_cache, variant, K):
    from uavsearch.native.bidirectional import BidirectionalBound
    from uavsearch.native.elementary import ElementaryBound

    p, s, opt = _root(problem_cache, K)
    lb = s.best_value
    starts = s._start_arrays()

    def run():
        if variant == "pairwise-priced":
            return None
        if variant.startswith("memory-"):
            labels = 64 if variant == "memory-dssr-64" else LABELS
            eb = ElementaryBound(s.bm, labels=labels, words=WORDS, problem=p, ng=4 if variant == "memory-ng4" else None)
            if variant == "memory-static":
                return eb.dssr(s.w, s.lam, starts, iterations=1, memory=_heaviest(s, eb.capacity), full_price=True,
                               lb=lb)
            return eb.dssr(s.w, s.lam, starts, iterations=ROUNDS, full_price=True, lb=lb)
        bb = BidirectionalBound(s.bm, p, LABELS, WORDS)
        if variant == "both-ends-static":
            return bb.dssr(s.w, s.lam, iterations=1, memory=_heaviest(s, bb.capacity), lb=lb)
        return bb.dssr(s.w, s.lam, iterations=ROUNDS, lb=lb)

    res = benchmark.pedantic(run, rounds=1, iterations=1)
    bound = s.root_bound if res is None else res.bound
    benchmark.extra_info.update({
        "variant": variant, "K": K, "kind": KIND, "bound": bound, "optimum": opt,
        "gap_above_optimum": (bound - opt) / opt, "priced_root_bound": s.root_bound,
        "memory": 0 if res is None else int(res.memory.size), "dssr_rounds": 0 if res is None else res.iterations,
        "labels": None if res is None else res.labels, "merges": None if res is None else res.merges,
        "pruned": None if res is None else res.pruned})
    assert bound >= opt * (1 - 1e-9)          # a bound below the optimum would be a defect, however fast


@pytest.mark.parametrize("labels", [0, LABELS])
@pytest.mark.parametrize("K", grid([12, 14], [5]))
def test_element_memory_in_bnb(benchmark, problem_cache, labels, K):
    """Where the bound is used, 1: bnb with the element-memory DP at its roots (``elementary_labels``) or without."""
    p = build_problem(dense_instance(0) if KIND == "dense" else scattered_instance(3), K, dilated=False)
    solve(p, "bnb", options=SolveOptions(time_limit=1.0))      # the kernels compiled outside the timing
    opts = SolveOptions(time_limit=TIME_LIMIT, solver_options={"elementary_labels": labels} if labels else {})
    r = benchmark.pedantic(solve, args=(p, "bnb"), kwargs={"options": opts}, rounds=1, iterations=1)
    el = r.extra.get("elementary") or {}
    benchmark.extra_info.update({"labels": labels, "K": K, "status": r.status.value, "objective": r.objective,
                                 "bound": r.bound, "gap": r.gap, "nodes": r.nodes, "root_bound": r.extra["root_bound"],
                                 "memory": el.get("memory"), "dssr_rounds": el.get("iterations"),
                                 "merges": el.get("merges")})


FIXINGS = ["flow-fixed", "flow-fixed-elementary", "flow-fixed-bidirectional"]


@pytest.mark.skipif("highs" not in available_backends(), reason="HiGHS is not installed")
@pytest.mark.parametrize("formulation", FIXINGS)
@pytest.mark.parametrize("K", grid([12, 14], [5]))
def test_fixing_variants(benchmark, problem_cache, formulation, K):
    """Where the bound is used, 2: the state fixing before HiGHS (one thread), the fixing's time included: the
    pairs each fixing keeps and what that does to the MILP."""
    p = build_problem(dense_instance(1) if KIND == "dense" else scattered_instance(3), K, dilated=False)
    opts = SolveOptions(time_limit=TIME_LIMIT, threads=1)
    r = benchmark.pedantic(solve, args=(p, "highs", formulation), kwargs={"options": opts}, rounds=1, iterations=1)
    fx = r.extra.get("fixing", {})
    benchmark.extra_info.update({"formulation": formulation, "K": K, "status": r.status.value,
                                 "objective": r.objective, "bound": r.bound, "gap": r.gap,
                                 "pairs_kept": fx.get("pairs_kept"), "pairs_alive": fx.get("pairs_alive"),
                                 "fixing_seconds": fx.get("fixing_seconds"), "build_seconds": r.build_seconds,
                                 "solve_seconds": r.solve_seconds})


@pytest.mark.parametrize("variant", ["search-root", "master", "master-with-cuts", "branch-and-price"])
def test_team_bounds(benchmark, variant):
    """Teams: two fixed wings on dense-0 K = 10 (smoke: scattered-3 K = 4), from the coordinate ascent's plan: the
    team search's root bound, the set-packing master over elementary walks, the master with three rounds of rank-1
    triple cuts priced exactly (SR cuts on), and branch and price on the master (20 s)."""
    from uavsearch.native.team import TeamBranchAndBound
    from uavsearch.native.team_bp import team_bp_bound
    from uavsearch.native.team_cuts import team_cut_bound
    from uavsearch.native.team_lp import team_lp_bound
    from uavsearch.problem.team import build_team
    from uavsearch.solvers.team import ascent, sequential

    K = grid(10, 4)
    team = build_team(dense_instance(0) if KIND == "dense" else scattered_instance(3), [Platform(), Platform()], K,
                      dilated=False)
    walks, value, _ = ascent(team, sequential(team).walks)
    plan = [[(wp.k, m.index_of(wp.node)) for wp in w.waypoints] for m, w in zip(team.members, walks)]

    def run():
        t = time.perf_counter()
        if variant == "search-root":
            s = TeamBranchAndBound(team)
            s.offer(plan)
            s.prepare()
            return s.root_bound, {}
        if variant == "master":
            r = team_lp_bound(team, plan=plan)
            return r.bound, {"iterations": r.iterations, "columns": r.columns}
        if variant == "master-with-cuts":
            r = team_cut_bound(team, plan=plan, rounds=3)
            return r.bound, {"iterations": r.iterations, "columns": r.columns, "cuts": len(r.cuts),
                             "without_cuts": r.without_cuts, "seconds": time.perf_counter() - t}
        r = team_bp_bound(team, plan=plan, time_limit=grid(20.0, 5.0))
        return r.bound, {"nodes": r.nodes, "open": r.open, "depth": r.depth, "closed": r.converged,
                         "seconds": time.perf_counter() - t}

    bound, more = benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update({"variant": variant, "K": K, "plan": value, "bound": bound,
                                 "gap_above_plan": (bound - value) / value, **more})
    assert bound >= value * (1 - 1e-9)
