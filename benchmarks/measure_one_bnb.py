"""One bnb run on a dense instance (free start, the paper's graph), as a JSON line on stdout: for before/after
comparisons across two checkouts of the package, one fresh process per run, so that the runs can be interleaved
by a shell loop (``PYTHONPATH=<checkout>/src``).  Only APIs both sides have are used.

    python benchmarks/measure_one_bnb.py LABEL K SEED THREADS [TIME_LIMIT] [PRICE_DEPTH]

The seconds are node fixing plus the search, after the kernels are loaded (a run on K = 8 first).
"""
import json
import sys
import time

from uavsearch.native.search import search_problem
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

label, K, seed, threads = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
limit = float(sys.argv[5]) if len(sys.argv) > 5 and sys.argv[5] != "none" else None
options = {"price_depth": int(sys.argv[6])} if len(sys.argv) > 6 else {}
search_problem(build_problem(dense_instance(0), 8, dilated=False))          # the kernels loaded first
p = build_problem(dense_instance(seed), K, dilated=False)
t = time.perf_counter()
run = search_problem(p, time_limit=limit, threads=threads, **options)
seconds = time.perf_counter() - t
value = run.solver.best_value
print(json.dumps({"label": label, "K": K, "seed": seed, "threads": threads, "time_limit": limit, **options,
                  "price_depth_used": run.solver.price_depth, "nodes": run.solver.nodes, "value": value,
                  "bound": run.upper_bound, "gap": (run.upper_bound - value) / value, "finished": run.finished,
                  "seconds": round(seconds, 2)}), flush=True)
