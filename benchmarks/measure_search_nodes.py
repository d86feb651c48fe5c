"""Issue 20's safety check: the single-aircraft search visits exactly the nodes it visited before the redesign,
and takes no longer.  Two source trees, interleaved in one run on one machine:

    python benchmarks/measure_search_nodes.py OUT.jsonl OLD_SRC NEW_SRC [K,K,...] [REPEATS]

(``OLD_SRC``/``NEW_SRC``: the ``src`` folders of two checkouts, e.g. a ``git worktree`` of the commit before.)
Each run is a fresh interpreter with that tree first on ``PYTHONPATH``, solving dense seed 0 with bnb (the kernels
loaded before the clock, as always); a line per (tree, K, repeat) with nodes, objective and solve seconds.
"""
import json
import os
import subprocess
import sys

CODE = r"""
import json, sys, time
import uavsearch
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance
from uavsearch.solvers import solve
K = int(sys.argv[1])
p = build_problem(dense_instance(0), K)
solve(build_problem(dense_instance(0), 4), "bnb")            # kernels loaded (compiled once per tree)
r = solve(p, "bnb")
print(json.dumps({"nodes": r.nodes, "objective": r.objective, "status": r.status.value,
                  "solve_seconds": r.solve_seconds, "build_seconds": r.build_seconds,
                  "package": uavsearch.__file__}))
"""

out, old, new = sys.argv[1], sys.argv[2], sys.argv[3]
Ks = [int(k) for k in (sys.argv[4] if len(sys.argv) > 4 else "14,16,20").split(",")]
repeats = int(sys.argv[5]) if len(sys.argv) > 5 else 3
with open(out, "a", encoding="utf-8") as f:
    for K in Ks:
        for rep in range(repeats):
            for name, src in (("before", old), ("after", new)):          # interleaved
                env = {**os.environ, "PYTHONPATH": src}
                res = subprocess.run([sys.executable, "-c", CODE, str(K)], env=env, capture_output=True, text=True,
                                     check=True, timeout=1800)
                row = {"tree": name, "K": K, "repeat": rep, **json.loads(res.stdout.strip().splitlines()[-1])}
                f.write(json.dumps(row) + "\n")
                f.flush()
                print(json.dumps(row), flush=True)
