"""ng-sets for the element-memory DP (issue 24): the root bound with the whole memory against ng-sets of radius m.

    python benchmarks/measure_elementary_ng.py OUT.jsonl K,K SEEDS M,M,... [LABELS] [WORDS] [ITERATIONS]

``M``: ``x`` for the whole memory, or the ng radius in lattice moves.  Dense maps, the paper graph after node
fixing, bnb's root prices and incumbent (``prepare``), then DSSR with the incumbent as the known walk.  One line per
(K, seed, M): the incumbent, the priced pairwise root bound and its gap, the memory DP's bound and gap, the memory
size, DSSR rounds, merges, the most labels of a state and the seconds.
"""
import json
import sys
import time

from uavsearch.native.elementary import ElementaryBound, root_states
from uavsearch.native.search import BranchAndBound, fix_nodes
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

out = sys.argv[1]
Ks = [int(k) for k in sys.argv[2].split(",")]
seeds = [int(s) for s in sys.argv[3].split(",")]
ngs = [None if s == "x" else int(s) for s in sys.argv[4].split(",")]
labels = int(sys.argv[5]) if len(sys.argv) > 5 else 512
words = int(sys.argv[6]) if len(sys.argv) > 6 else 4
iters = int(sys.argv[7]) if len(sys.argv) > 7 else 40
with open(out, "a", encoding="utf-8") as f:
    for K in Ks:
        for seed in seeds:
            p, _ = fix_nodes(build_problem(dense_instance(seed), K))
            bb = BranchAndBound(p)
            bb.prepare()
            inc, starts = bb.best_value, root_states(p, bb.bm)
            for ng in ngs:                                   # interleaved on each instance
                t = time.perf_counter()
                eb = ElementaryBound(bb.bm, labels=labels, words=words, problem=p, ng=ng)
                res = eb.dssr(bb.w, bb.lam, starts, iterations=iters, full_price=True, lb=inc, target=inc)
                row = {"K": K, "seed": seed, "ng": ng, "labels": labels, "words": words, "inc": inc,
                       "root": bb.root_bound, "gap_root": 100 * (bb.root_bound / inc - 1), "bound": res.bound,
                       "gap": 100 * (max(res.bound, inc) / inc - 1), "memory": int(res.memory.size),
                       "it": res.iterations, "merges": res.merges, "max_labels": res.max_labels,
                       "s": round(time.perf_counter() - t, 2)}
                f.write(json.dumps(row) + "\n")
                f.flush()
                print(json.dumps(row), flush=True)
