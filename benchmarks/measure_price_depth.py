"""How deep bnb's Lagrangian prices should reach (issue 24): node fixing and the search on the paper's dense
instances (free start, the paper's graph), one process, for each price depth (steps ``k < depth`` take the smaller of
the plain and the priced bound; the default is 3).

    python benchmarks/measure_price_depth.py OUT.jsonl K SEED[,SEED...] DEPTH[,DEPTH...] LABEL

One line per run: nodes, the optimum, whether the search finished, seconds (build and search).  A line already in
OUT is not run again.
"""
import sys
import time

from uavsearch.native.search import search_problem
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out, K = sys.argv[1], int(sys.argv[2])
seeds = [int(s) for s in sys.argv[3].split(",")]
depths = [int(x) for x in sys.argv[4].split(",")]
label = sys.argv[5]
done = done_keys(out)
search_problem(build_problem(dense_instance(0), 8, dilated=False))          # the kernels loaded first
for s in seeds:
    p = build_problem(dense_instance(s), K, dilated=False)
    for depth in depths:
        key = f"{label}/K{K}/s{s}/depth{depth}"
        if key in done:
            continue
        t = time.perf_counter()
        run = search_problem(p, price_depth=depth)
        record(out, {"key": key, "label": label, "K": K, "seed": s, "price_depth": depth, "nodes": run.solver.nodes,
                     "value": run.solver.best_value, "finished": run.finished,
                     "seconds": round(time.perf_counter() - t, 2)})
