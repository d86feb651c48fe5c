"""The LP over walks beside the optima: how far the strongest price bound is from the walk it bounds.

    python benchmarks/summarize_dual.py DUAL.jsonl TARGETS.jsonl

DUAL.jsonl from ``measure_dual.py``; TARGETS.jsonl from ``measure_targets.py`` (its proved optima, or at K = 30
its best walks: the 10 s runs on two processes and the 300 s runs on one).  One row per K: the medians (and
ranges) over the seeds of the root bound of bnb's 100 subgradient steps and of the LP over walks, both in %
above the reference walk, and of the column generation's time.
"""
import json
import statistics
import sys
from collections import defaultdict

dual = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
targets = [json.loads(line) for line in open(sys.argv[2]) if line.strip()]
best = defaultdict(dict)                 # (K, seed) -> {limit: objective}; proved ones under "optimum"
for t in targets:
    if t.get("what") != "bnb" or t.get("kind") != "dense" or t.get("objective") is None:
        continue
    slot = "optimum" if t["status"] == "optimal" else f"{t['limit']:g} s"
    best[t["K"], t["seed"]][slot] = max(best[t["K"], t["seed"]].get(slot, 0.0), t["objective"])


def pct(xs):
    return f"{statistics.median(xs):.2f} % ({min(xs):.2f}-{max(xs):.2f})"


print("| K | seeds | reference walk | bnb root bound (100 subgradient steps) above it | LP over walks above it | "
      "LP over walks below the root bound | column generation: median time, iterations |")
print("|---:|---|---|---:|---:|---:|---:|")
by_k = defaultdict(list)
for d in dual:
    by_k[d["K"]].append(d)
for K in sorted(by_k):
    rows = by_k[K]
    refs = [best[K, d["seed"]] for d in rows]
    kinds = ["optimum"] if all("optimum" in r for r in refs) else sorted({k for r in refs for k in r}, reverse=True)
    for kind in kinds:
        use = [(d, r[kind]) for d, r in zip(rows, refs) if kind in r]
        if not use:
            continue
        sub = [100 * (d["subgradient_bound"] / v - 1) for d, v in use]
        lp = [100 * (d["dual"] / v - 1) for d, v in use]
        down = [100 * (1 - d["dual"] / d["subgradient_bound"]) for d, _ in use]
        seeds = sorted(d["seed"] for d, _ in use)
        name = "the proved optimum" if kind == "optimum" else f"the best walk of a {kind} run"
        print(f"| {K} | {seeds[0]}-{seeds[-1]} | {name} | {pct(sub)} | {pct(lp)} | {pct(down)} | "
              f"{statistics.median(d['seconds'] for d, _ in use):.2f} s, "
              f"{statistics.median(d['iterations'] for d, _ in use):.0f} |")
