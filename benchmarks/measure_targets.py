"""Issues 10 and 13, their targets measured in one run on an idle machine (resumable: one JSON line per run).

    python benchmarks/measure_targets.py OUT.jsonl [GROUP ...]

Groups (all by default): ``k14`` (dense K = 14, seeds 0-19, one and two processes), ``k20`` (dense K = 20,
seeds 0-9), ``k24`` (dense K = 24, seeds 0-4, two processes, 480 s), ``scattered24`` (seeds 0-4), ``area``
(the dense prior on a 500 x 500 grid, K = 14), ``anytime30`` (dense K = 30, 10 s, seeds 0-4), ``anytimeK``
(the same at K = 22-28: where a 10 s run still certifies a small gap), ``long30`` (dense K = 30, seeds 0-4,
one process, 300 s: the best walks known, to tell the relaxation's gap from the incumbent's), ``beam-anytime``
and ``beam24`` (K = 22 and 30 at 10 s, K = 24 proved: without and with the beam incumbent, interleaved), ``search``
(compiled against Python search, dense K = 14/16, seeds 0-2), ``team10`` (two fixed wings, K = 10, seeds 0-9,
two processes), ``team12`` (K = 12, seeds 0-2, 120 s); issue 24's ``team14`` (two fixed wings, K = 14, seeds
0-9, 60 s), ``team3x10`` (three, K = 10, seeds 0-9, 60 s) and ``team5x12`` (five, K = 12, seeds 0-2, 60 s).
A line already in OUT is not run again, so an interrupted run resumes where it stopped.
"""
import json
import os
import sys
import time

from conftest import scaled_dense_scenario          # benchmarks/ is this script's directory
from uavsearch.problem import build_problem
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance, scattered_instance
from uavsearch.solvers import SolveOptions, solve
from uavsearch.native.search import BranchAndBound, fix_nodes
from uavsearch.solvers.team import solve_team

out_path = sys.argv[1]
groups = sys.argv[2:] or ["k14", "k20", "k24", "scattered24", "area", "anytime30", "search", "team10", "team12"]
done = set()
if os.path.exists(out_path):
    with open(out_path) as f:
        done = {json.loads(line)["key"] for line in f if line.strip()}


def record(key, **kw):
    kw = {"key": key, **kw}
    with open(out_path, "a") as f:
        f.write(json.dumps(kw) + "\n")
    print(json.dumps(kw), flush=True)


def instance(kind, seed):
    if kind == "area":
        return scaled_dense_scenario(500, 500)
    return dense_instance(seed) if kind == "dense" else scattered_instance(seed)


def single(kind, K, seed, threads, limit):
    key = f"bnb/{kind}/K{K}/s{seed}/t{threads}/lim{limit:g}"
    if key in done:
        return
    t = time.perf_counter()
    p = build_problem(instance(kind, seed), K, **({"dilated": False} if kind == "area" else {}))
    r = solve(p, "bnb", options=SolveOptions(time_limit=limit, threads=threads))
    dt = time.perf_counter() - t
    record(key, what="bnb", kind=kind, K=K, seed=seed, threads=threads, limit=limit, status=r.status.value,
           objective=r.objective, bound=r.bound, gap=r.gap, root_bound=r.extra["root_bound"], nodes=r.nodes,
           solve_seconds=r.solve_seconds, build_seconds=r.build_seconds, seconds=dt, nodes_kept=r.extra["nodes_kept"])


def beam_ab(kind, K, seed, threads, limit, width):
    """The whole solve (node fixing, root work, search) with the beam incumbent of ``width`` (0: off)."""

    key = f"ab/{kind}/K{K}/s{seed}/t{threads}/lim{limit:g}/beam{width}"
    if key in done:
        return
    t = time.perf_counter()
    p, _ = fix_nodes(build_problem(instance(kind, seed), K))
    bb = BranchAndBound(p, time_limit=limit, beam_width=width)
    finished, bound = bb.solve(threads)
    dt = time.perf_counter() - t
    record(key, what="beam-ab", kind=kind, K=K, seed=seed, threads=threads, limit=limit, beam_width=width,
           finished=finished, objective=bb.best_value, bound=bound, gap=bound / bb.best_value - 1,
           root_bound=bb.root_bound, nodes=bb.nodes, seconds=dt)


def search_variant(K, seed, compiled):
    key = f"search/dense/K{K}/s{seed}/{'compiled' if compiled else 'python'}"
    if key in done:
        return
    p, _ = fix_nodes(build_problem(dense_instance(seed), K))
    s = BranchAndBound(p, compiled=compiled)
    t = time.perf_counter()
    finished, bound = s.solve(1)
    dt = time.perf_counter() - t
    record(key, what="search", K=K, seed=seed, compiled=compiled, finished=finished, objective=s.best_value,
           nodes=s.nodes, seconds=dt, us_per_node=1e6 * dt / max(s.nodes, 1))


def team(K, seed, threads, limit, aircraft=2):
    key = f"team/dense/K{K}/s{seed}/t{threads}/lim{limit:g}" + (f"/A{aircraft}" if aircraft != 2 else "")
    if key in done:
        return
    tm = build_team(dense_instance(seed), [Platform()] * aircraft, K, dilated=False)
    t = time.perf_counter()
    r = solve_team(tm, "bnb", options=SolveOptions(time_limit=limit, threads=threads))
    dt = time.perf_counter() - t
    record(key, what="team", aircraft=aircraft, K=K, seed=seed, threads=threads, limit=limit, status=r.status.value,
           objective=r.objective, bound=r.bound, gap=r.gap, root_bound=r.extra["root_bound"],
           sequential=r.extra["sequential_objective"], nodes=r.nodes, seconds=dt)


solve(build_problem(dense_instance(0), 6), "bnb")            # load the compiled kernels outside the timings
solve_team(build_team(dense_instance(0), [Platform(), Platform()], 3, dilated=False), "bnb")
for g in groups:
    if g == "k14":
        for s in range(20):
            for th in (1, 2):
                single("dense", 14, s, th, 60)
    elif g == "k20":
        for s in range(10):
            for th in (1, 2):
                single("dense", 20, s, th, 120)
    elif g == "k24":
        for s in range(5):
            single("dense", 24, s, 2, 480)
    elif g == "scattered24":
        for s in range(5):
            for th in (1, 2):
                single("scattered", 24, s, th, 120)
    elif g == "area":
        for th in (1, 2):
            single("area", 14, 0, th, 60)
    elif g == "anytime30":
        for s in range(5):
            single("dense", 30, s, 2, 10)
    elif g == "anytimeK":
        for K in (22, 24, 26, 28):
            for s in range(5):
                single("dense", K, s, 2, 10)
    elif g == "long30":
        for s in range(5):
            single("dense", 30, s, 1, 300)
    elif g in ("beam-anytime", "beam24"):              # with and without the beam, interleaved
        from uavsearch.native.beam import BEAM_WIDTH

        for K in ((22, 30) if g == "beam-anytime" else (24,)):
            for s in range(5):
                for width in (0, BEAM_WIDTH):
                    beam_ab("dense", K, s, 2, 10 if g == "beam-anytime" else 480, width)
    elif g == "search":
        for K in (14, 16):
            for s in range(3):
                for c in (False, True):
                    search_variant(K, s, c)
    elif g == "team10":
        for s in range(10):
            team(10, s, 2, 60)
    elif g == "team12":
        for s in range(3):
            team(12, s, 2, 120)
    elif g == "team14":                                # issue 24: two aircraft, K = 14, seeds 0-9
        for s in range(10):
            team(14, s, 2, 60)
    elif g == "team3x10":                              # issue 24: three aircraft, K = 10
        for s in range(10):
            team(10, s, 2, 60, aircraft=3)
    elif g == "team5x12":                              # issue 24: five aircraft, K = 12, the gap after 60 s
        for s in range(3):
            team(12, s, 2, 60, aircraft=5)
    else:
        raise SystemExit(f"unknown group {g!r}")
