"""One MILP solver on one fixed formulation over the paper's Table 1 instances (issue 24's HiGHS target).

    python benchmarks/measure_table1_fixed.py OUT.jsonl [FORMULATION] [SOLVER] [K,K,...] [SEEDS] [KINDS] [LIMIT]

The paper's reduced graph (as the sweep builds it), free start, one thread, the fixing's time included in the
seconds (wall, build + solve).  Each line: type, K, seed, status, objective, bound, pairs kept, the fixing's
seconds, the model's size and the seconds.  A line already in OUT is not run again (resumable).  Defaults:
``flow-fixed-bidirectional``, HiGHS, K = 6,8,10,12,14, seeds 0-19, dense and scattered, 10 s.
"""
import sys
import time

from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance, scattered_instance
from uavsearch.solvers import SolveOptions, solve

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

args = sys.argv[1:] + [None] * 7
out_path = args[0]
form = args[1] or "flow-fixed-bidirectional"
solver = args[2] or "highs"
Ks = [int(k) for k in (args[3] or "6,8,10,12,14").split(",")]
seeds = [int(s) for s in (args[4] or ",".join(map(str, range(20)))).split(",")]
kinds = (args[5] or "dense,scattered").split(",")
limit = float(args[6] or 10.0)
done = done_keys(out_path)

for K in Ks:
    for kind in kinds:
        for seed in seeds:
            key = f"{kind}/K{K}/s{seed}/{form}/{solver}/{limit:g}"
            if key in done:
                continue
            t = time.perf_counter()
            p = build_problem((dense_instance if kind == "dense" else scattered_instance)(seed), K, dilated=False)
            r = solve(p, solver, form, SolveOptions(time_limit=limit, threads=1))
            dt = time.perf_counter() - t
            fx = r.extra.get("fixing", {})
            record(out_path, {"key": key, "kind": kind, "K": K, "seed": seed, "formulation": form, "solver": solver,
                              "time_limit": limit, "status": r.status.value, "objective": r.objective, "bound": r.bound,
                              "pairs_kept": fx.get("pairs_kept"), "pairs_alive": fx.get("pairs_alive"),
                              "fixing_seconds": fx.get("fixing_seconds"), "elementary": fx.get("elementary"),
                              "columns": r.size.variables if r.size else None,
                              "rows": r.size.constraints if r.size else None,
                              "build_seconds": r.build_seconds, "solve_seconds": r.solve_seconds, "seconds": dt})
