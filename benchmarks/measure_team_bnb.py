"""The team branch and bound on the paper's dense instances: two fixed wings, free starts, the paper's graph.

    python benchmarks/measure_team_bnb.py K[,K...] SEED[,SEED...] TIME_LIMIT [THREADS]

prints one line per run: status, objective, bound, gap, the sequential plan's value, root bounds, nodes, time.
"""
import sys
import time

from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.result import SolveOptions
from uavsearch.solvers.team import solve_team

Ks = [int(x) for x in sys.argv[1].split(",")]
seeds = [int(x) for x in sys.argv[2].split(",")]
limit = float(sys.argv[3])
threads = int(sys.argv[4]) if len(sys.argv) > 4 else 1
for K in Ks:
    for s in seeds:
        team = build_team(dense_instance(s), [Platform(), Platform()], K, dilated=False)
        t = time.perf_counter()
        r = solve_team(team, "bnb", options=SolveOptions(time_limit=limit, threads=threads))
        dt = time.perf_counter() - t
        print(f"K={K} seed={s} {r.status.value} obj={r.objective:.5f} bound={r.bound:.5f} gap={r.gap:.4f} "
              f"seq={r.extra['sequential_objective']:.5f} root={r.extra['root_bound']:.5f} "
              f"plainroot={r.extra['plain_root_bound']:.5f} nodes={r.nodes} {dt:.1f}s", flush=True)
