"""Would state fixing by the element-memory DP's through-state bounds (both ends, joined at every step) cut bnb's
nodes, not only their cost?  One process: the default search (pairwise state fixing) against the same search with
the pairs the bidirectional bounds fix out killed too (``models/fixing.py``'s settings; ``LIMIT`` seconds for it, the
fixing's own time budget: DSSR stops at half of it and the joins at every step run only with six rounds' worth left).

    python benchmarks/measure_element_state_fixing.py K SEEDS [LIMIT]

One JSON line per seed (records: ``docs/results/element-state-fixing.jsonl``).
"""
import json
import sys
import time

import numpy as np
from uavsearch.defaults import FIX_TOLERANCE
from uavsearch.models.fixing import BIDIRECTIONAL_FIXING
from uavsearch.native.bounds import ThroughBounds
from uavsearch.native.search import BranchAndBound, fix_nodes, search_problem
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

K, seeds = int(sys.argv[1]), [int(s) for s in sys.argv[2].split(",")]
LIMIT = float(sys.argv[3]) if len(sys.argv) > 3 else None
search_problem(build_problem(dense_instance(0), 8, dilated=False))
for seed in seeds:
    p, _ = fix_nodes(build_problem(dense_instance(seed), K, dilated=False))
    out = {"K": K, "seed": seed}
    for mode in ("pairwise", "bidirectional"):
        s = BranchAndBound(p)
        t0 = time.perf_counter()
        roots = s.prepare()
        t1 = time.perf_counter()
        if mode == "bidirectional":
            tb = ThroughBounds(p, iterations=0, traced_roots=0, rollouts=0, bound=s.bm)
            tb.use_search_root(s)
            rec = tb.tighten_bidirectional(s.best_value, rel_tol=FIX_TOLERANCE, time_limit=LIMIT, **BIDIRECTIONAL_FIXING)
            if tb.walk is not None and tb.walk_value > s.best_value:
                s._offer(tb.walk)
            s._through.bound = np.minimum(s._through.bound, tb.bound)
            s._fixed_at = -np.inf
            s._refix_states(s.best_value)
            lam, const = s._priced()
            V, r = s.bm.value_to_go(lam, 1)
            roots = s._ranked_roots(s._start_arrays(), V, r, const)
            out["memory"] = rec.get("memory")
            out["joined"] = rec.get("joined_every_step")
        t2 = time.perf_counter()
        s.search_roots(roots)
        t3 = time.perf_counter()
        out[mode] = {"nodes": s.nodes, "states_kept": int(s.bm.alive.sum()), "value": s.best_value,
                     "root_work": round(t1 - t0, 2), "fixing": round(t2 - t1, 2), "search": round(t3 - t2, 2)}
    print(json.dumps(out), flush=True)
