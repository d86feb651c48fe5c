"""How deep bnb's Lagrangian prices should reach (issue 24): node fixing and the search on the paper's dense
instances (free start, the paper's graph), one process, for each price depth (steps ``k < depth`` take the smaller of
the plain and the priced bound; the default is 3).

    python benchmarks/measure_price_depth.py K SEED[,SEED...] DEPTH[,DEPTH...] LABEL >> OUT.jsonl

One JSON line per run: nodes, the optimum, whether the search finished, seconds (build and search).
"""
import json
import sys
import time

from uavsearch.native.search import search_problem
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

K = int(sys.argv[1])
seeds = [int(s) for s in sys.argv[2].split(",")]
depths = [int(x) for x in sys.argv[3].split(",")]
search_problem(build_problem(dense_instance(0), 8, dilated=False))          # the kernels loaded first
for s in seeds:
    p = build_problem(dense_instance(s), K, dilated=False)
    for depth in depths:
        t = time.perf_counter()
        run = search_problem(p, price_depth=depth)
        print(json.dumps({"K": K, "seed": s, "price_depth": depth, "nodes": run.solver.nodes,
                          "value": run.solver.best_value, "finished": run.finished,
                          "seconds": round(time.perf_counter() - t, 2), "label": sys.argv[4]}), flush=True)
