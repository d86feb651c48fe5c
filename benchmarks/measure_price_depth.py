"""How deep bnb's Lagrangian prices should reach (issue 24): node fixing and the search on the paper's dense
instances (free start, the paper's graph), one process, for each price depth (steps ``k < depth`` take the smaller of
the plain and the priced bound; the default is `default_price_depth(K)`, at least 3).

    python benchmarks/measure_price_depth.py OUT.jsonl K SEED[,SEED...] DEPTH[,DEPTH...] LABEL [VARIANT[,VARIANT]] [THREADS]

DEPTH ``default``: the package's rule (``native.search.default_price_depth``, recorded as the depth it gives).

VARIANT ``kept`` (the default): the priced rewards are kept up to date element by element, as the plain ones are;
``multiplied``: multiplied out at every priced node (the records of label ``idle`` are the kernel before 2026-12-18,
which also ran the plain DP at every node; now the priced DP runs first and the plain one only when a child
survives it).  The variants run one after
the other on each instance and depth.

One line per run: nodes, the optimum, whether the search finished, seconds (build and search).  A line already in
OUT is not run again.
"""
import sys
import time

from uavsearch.native.search import default_price_depth, search_problem
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out, K = sys.argv[1], int(sys.argv[2])
seeds = [int(s) for s in sys.argv[3].split(",")]
depths = [default_price_depth(K) if x == "default" else int(x) for x in sys.argv[4].split(",")]
label = sys.argv[5]
variants = sys.argv[6].split(",") if len(sys.argv) > 6 else ["kept"]
threads = int(sys.argv[7]) if len(sys.argv) > 7 else 1
done = done_keys(out)
search_problem(build_problem(dense_instance(0), 8, dilated=False))          # the kernels loaded first
for s in seeds:
    p = build_problem(dense_instance(s), K, dilated=False)
    for depth in depths:
        for variant in variants:
            key = f"{label}/K{K}/s{s}/depth{depth}/{variant}" + (f"/threads{threads}" if threads > 1 else "")
            if key in done:
                continue
            t = time.perf_counter()
            run = search_problem(p, price_depth=depth, kept_prices=variant == "kept", threads=threads)
            record(out, {"key": key, "label": label, "K": K, "seed": s, "price_depth": depth,
                         "priced_rewards": variant, "threads": threads, "nodes": run.solver.nodes, "value": run.solver.best_value,
                         "finished": run.finished, "seconds": round(time.perf_counter() - t, 2)})
