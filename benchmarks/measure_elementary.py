"""The element-memory DP at bnb's root (issue 24), measured against bnb without it, interleaved in one run.

    python benchmarks/measure_elementary.py OUT.jsonl [K,K,...] [SEEDS] [LABELS,...]

Each line: instance type, K, seed, labels per state (0: the bound off), status, objective, root bound, the
memory DP's bound, memory size, DSSR iterations, labels, merges, its seconds, nodes, wall seconds.  A line
already in OUT is not run again (resumable).  Defaults: K = 10,12,14, seeds 0-4, labels 0,64,256,512.
"""
import sys
import time

from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance, scattered_instance
from uavsearch.solvers import SolveOptions, solve

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out_path = sys.argv[1]
Ks = [int(k) for k in (sys.argv[2] if len(sys.argv) > 2 else "10,12,14").split(",")]
seeds = [int(s) for s in (sys.argv[3] if len(sys.argv) > 3 else "0,1,2,3,4").split(",")]
labels = [int(s) for s in (sys.argv[4] if len(sys.argv) > 4 else "0,64,256,512").split(",")]
done = done_keys(out_path)

for K in Ks:
    for kind in ("dense", "scattered"):
        for seed in seeds:
            p = build_problem((dense_instance if kind == "dense" else scattered_instance)(seed), K)
            for L in labels:                                   # interleaved: every variant on each instance in turn
                key = f"{kind}/K{K}/s{seed}/L{L}"
                if key in done:
                    continue
                t = time.perf_counter()
                r = solve(p, "bnb", options=SolveOptions(solver_options={"elementary_labels": L} if L else {}))
                dt = time.perf_counter() - t
                el = r.extra.get("elementary", {})
                row = {"key": key, "kind": kind, "K": K, "seed": seed, "labels": L, "status": r.status.value,
                       "objective": r.objective, "root_bound": r.extra["root_bound"], "nodes": r.nodes,
                       "solve_seconds": r.solve_seconds, "seconds": dt, **{f"elementary_{k}": v for k, v in el.items()}}
                record(out_path, row)
