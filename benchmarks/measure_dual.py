"""The LP over walks (the exact Lagrangian dual of bnb's bound) on the dense instances, beside bnb's root bound.

    python benchmarks/measure_dual.py OUT.jsonl [K ...]

For each K (default 14 20 24 30) and seeds 0-4: the node-fixed problem bnb solves, its root bound after 100
subgradient steps, and the dual's value by column generation (:func:`uavsearch.native.walk_lp.walk_lp_bound`).
``summarize_dual.py`` sets them beside the optima (or best walks) of a ``measure_targets.py`` run.  Resumable:
one JSON line per run; a line already in OUT is not run again.
"""
import sys

from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance
from uavsearch.native.search import fix_nodes
from uavsearch.native.walk_lp import walk_lp_bound

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out_path = sys.argv[1]
Ks = [int(k) for k in sys.argv[2:]] or [14, 20, 24, 30]
done = done_keys(out_path)
for K in Ks:
    for seed in range(5):
        key = f"dual/dense/K{K}/s{seed}"
        if key in done:
            continue
        p, _ = fix_nodes(build_problem(dense_instance(seed), K))
        r = walk_lp_bound(p)
        line = dict(key=key, K=K, seed=seed, nodes_kept=p.n, dual=r.bound, lp_value=r.lp_value,
                    converged=r.converged, subgradient_bound=r.subgradient_bound, iterations=r.iterations,
                    columns=r.columns, seconds=r.seconds, walk_value=r.value)
        record(out_path, line)
