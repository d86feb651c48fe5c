"""Model sizes under the default (exact) reduction, for a before/after of the reduction itself.

``python benchmarks/measure_model_sizes.py SRC`` prints one JSON line per instance and K: the reduced graph's
nodes, its (step, node) pairs and each formulation's (variables, rows, nonzeros), built by the package in SRC
(a worktree of another commit, for the "before"; the current tree's ``src`` for the "after").
"""

import json
import sys

if __name__ == "__main__":
    sys.path.insert(0, sys.argv[1])
    from uavsearch.models import build_spec
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance, scattered_instance

    for name, sc in [("dense-0", dense_instance(0)), ("scattered-0", scattered_instance(0))]:
        for K in (10, 14):
            p = build_problem(sc, K)
            row = {"instance": name, "K": K, "nodes": int(p.n), "pairs": int(p.reach.sum())}
            for f in ("paper-corrected", "paper-reduced", "flow", "flow-fixed"):
                z = build_spec(p, f).size()
                row[f] = (z.variables, z.constraints, z.nonzeros)
            print(json.dumps(row), flush=True)
