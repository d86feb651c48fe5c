"""Issue 10/13 measurements on an idle machine: bnb and team bnb, one process against two.

    python benchmarks/measure_two_cores.py OUT.json
"""
import json
import sys
import time
from uavsearch.scenario import dense_instance, scattered_instance, Platform
from uavsearch.problem import build_problem
from uavsearch.problem.team import build_team
from uavsearch.solvers import solve, SolveOptions
from uavsearch.solvers.team import solve_team
out = []


def rec(**kw):
    out.append(kw)
    print(json.dumps(kw), flush=True)


solve(build_problem(dense_instance(0), 6), "bnb")   # warm the kernels
for kind, K, seeds, lim in (("dense", 14, range(10), 60), ("dense", 18, (0, 1), 120), ("dense", 20, (0, 1), 120),
                            ("scattered", 24, range(5), 120)):
    for s in seeds:
        p = build_problem(dense_instance(s) if kind == "dense" else scattered_instance(s), K)
        for th in (1, 2):
            t = time.perf_counter()
            r = solve(p, "bnb", options=SolveOptions(time_limit=lim, threads=th))
            rec(what="bnb", kind=kind, K=K, seed=s, threads=th, status=r.status.value, objective=r.objective,
                bound=r.bound, root_bound=r.extra["root_bound"], nodes=r.nodes, seconds=time.perf_counter() - t)
for K, seeds, lim in ((8, (0, 1, 2), 120), (10, (0,), 60)):
    for s in seeds:
        team = build_team(dense_instance(s), [Platform(), Platform()], K, dilated=False)
        for th in (1, 2):
            t = time.perf_counter()
            r = solve_team(team, "bnb", options=SolveOptions(time_limit=lim, threads=th))
            rec(what="team", kind="dense", K=K, seed=s, threads=th, status=r.status.value, objective=r.objective,
                bound=r.bound, root_bound=r.extra["root_bound"], nodes=r.nodes, seconds=time.perf_counter() - t)
json.dump(out, open(sys.argv[1], "w"), indent=1)
