"""State fixing with and without the element-memory DP (issue 24), HiGHS on the fixed flow model, interleaved.

    python benchmarks/measure_fixing_elementary.py OUT.jsonl [K,K,...] [SEEDS] [TIME_LIMIT] [FORMULATIONS] [KINDS]

Each line: instance type, K, seed, formulation (``flow-fixed`` or ``flow-fixed-elementary``), status, objective,
bound, the pairs the fixing kept, the columns and rows of the model, the fixing's and HiGHS's seconds (one thread)
and the wall seconds.  A line already in OUT is not run again (resumable).  Defaults: K = 10,12,14, seeds 0-4,
dense and scattered, 60 s.
"""
import sys
import time

from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance, scattered_instance
from uavsearch.solvers import SolveOptions, solve

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out_path = sys.argv[1]
Ks = [int(k) for k in (sys.argv[2] if len(sys.argv) > 2 else "10,12,14").split(",")]
seeds = [int(s) for s in (sys.argv[3] if len(sys.argv) > 3 else "0,1,2,3,4").split(",")]
limit = float(sys.argv[4]) if len(sys.argv) > 4 else 60.0
forms = (sys.argv[5] if len(sys.argv) > 5 else "flow-fixed,flow-fixed-elementary").split(",")
kinds = (sys.argv[6] if len(sys.argv) > 6 else "dense,scattered").split(",")
done = done_keys(out_path)

for K in Ks:
    for kind in kinds:
        for seed in seeds:
            p = build_problem((dense_instance if kind == "dense" else scattered_instance)(seed), K)
            for form in forms:                                          # interleaved on each instance
                key = f"{kind}/K{K}/s{seed}/{form}"
                if key in done:
                    continue
                t = time.perf_counter()
                r = solve(p, "highs", form, SolveOptions(time_limit=limit, threads=1))
                dt = time.perf_counter() - t
                fx = r.extra.get("fixing", {})
                row = {"key": key, "kind": kind, "K": K, "seed": seed, "formulation": form, "status": r.status.value,
                       "objective": r.objective, "bound": r.bound, "pairs_kept": fx.get("pairs_kept"),
                       "pairs_alive": fx.get("pairs_alive"), "fixing_seconds": fx.get("fixing_seconds"),
                       "elementary": fx.get("elementary"),
                       "columns": r.size.variables if r.size else None, "rows": r.size.constraints if r.size else None,
                       "build_seconds": r.build_seconds, "solve_seconds": r.solve_seconds, "seconds": dt}
                record(out_path, row)
