"""Issue 10's ablation: what each idea of the native search buys, one run on an idle machine.

    python benchmarks/measure_ablation.py OUT.json [K,K...] [SEED,SEED...]

Dense free start (default K = 16, 18; seeds 0-2), one process unless said.  The search alone is timed (after
node fixing, on the kept nodes), except for the rows that switch node fixing off or use two processes, which
time the whole solve.  Prints one line per run and a markdown table (median over the seeds) at the end.
"""
import json
import statistics
import sys
import time

from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance
from uavsearch.solvers import SolveOptions, solve
from uavsearch.native.search import BranchAndBound, fix_nodes

out_path = sys.argv[1]
Ks = [int(x) for x in (sys.argv[2] if len(sys.argv) > 2 else "16,18").split(",")]
seeds = [int(x) for x in (sys.argv[3] if len(sys.argv) > 3 else "0,1,2").split(",")]

VARIANTS = {   # name -> BranchAndBound keywords (None: the whole solve, see below)
    "Python search, pairwise bound, no prices": dict(compiled=False, lagrangian_iterations=0),
    "Python search, + root prices (the previous default)": dict(compiled=False),
    "compiled loop, a matrix product per node, DP on all nodes": dict(kept_rewards=False, cone=False),
    "+ kept rewards": dict(cone=False),
    "+ reachable cone (the default)": dict(),
    "default without root prices": dict(lagrangian_iterations=0),
    "default without the DP-walk incumbents": dict(dp_incumbent=False),
    "default without the beam incumbent": dict(beam_width=0),
    "whole solve, without node fixing": None,
    "whole solve (node fixing), 1 process": None,
    "whole solve (node fixing), 2 processes": None,
}

solve(build_problem(dense_instance(0), 6), "bnb")              # load the compiled kernels outside the timings
records = []
for K in Ks:
    for s in seeds:
        full = build_problem(dense_instance(s), K)
        fixed, _ = fix_nodes(full)
        for name, kw in VARIANTS.items():
            t = time.perf_counter()
            if kw is None:
                if "without node fixing" in name:
                    bb = BranchAndBound(full, time_limit=600)
                    finished, _ = bb.solve(1)
                    value, nodes = bb.best_value, bb.nodes
                else:
                    r = solve(full, "bnb", options=SolveOptions(time_limit=600, threads=2 if "2 proc" in name else 1))
                    finished, value, nodes = r.status.value == "optimal", r.objective, r.nodes
            else:
                bb = BranchAndBound(fixed, time_limit=600, **kw)
                finished, _ = bb.solve(1)
                value, nodes = bb.best_value, bb.nodes
            dt = time.perf_counter() - t
            rec = dict(K=K, seed=s, variant=name, finished=finished, objective=value, nodes=nodes, seconds=dt)
            records.append(rec)
            print(json.dumps(rec), flush=True)
with open(out_path, "w") as f:
    json.dump(records, f, indent=1)

print("\n| variant | " + " | ".join(f"K = {K}: median time (nodes)" for K in Ks) + " |")
print("|---|" + "---:|" * len(Ks))
for name in VARIANTS:
    cells = []
    for K in Ks:
        rs = [r for r in records if r["K"] == K and r["variant"] == name]
        ok = all(r["finished"] for r in rs)
        cells.append(f"{statistics.median(r['seconds'] for r in rs):.3f} s "
                     f"({statistics.median(r['nodes'] for r in rs):,.0f}){'' if ok else ' (time limit)'}")
    print(f"| {name} | " + " | ".join(cells) + " |")
