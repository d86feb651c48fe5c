"""The team-master tables of docs/solvers.md from ``measure_team_lp.py``'s records.

    python benchmarks/summarize_team_lp.py docs/results/team-lp.jsonl

Table 1 (the bound): per instance, the team search's root bound and the master's converged bound, each as a gap
above the best plan known (the proved optimum where the search finished). Table 2 (a time limit): the team bnb
within its limit before (the search alone) and after (the master with the last third), the certified gap of each.
"""
import json
import sys
from collections import defaultdict

rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
by = defaultdict(dict)
for r in rows:
    key = r["key"].split("/")
    label = key[0] if key[0] in ("before", "after") else ""
    by[(r["aircraft"], r["K"], r["seed"])][(label, r["what"], r["limit"])] = r


def gap_of(b: float, best: float) -> str:
    return f"{b:.5f} ({100 * (b - best) / best:.1f} %)"


def best_plan(cells) -> float:
    vals = [c["objective"] if c["what"] == "bnb" else c["ascent"] for c in cells.values()]
    return max(v for v in vals if v is not None)


print("| aircraft | K | seed | best plan | proved | search's root bound (gap) | master's bound (gap) | master s, iterations |")
print("|---:|---:|---:|---:|---|---:|---:|---|")
for (A, K, s), cells in sorted(by.items()):
    lp = next((c for (lab, what, lim), c in cells.items() if what == "team_lp" and lim is None), None)
    bnb = next((c for (lab, what, lim), c in cells.items() if what == "bnb"), None)
    if lp is None or bnb is None:
        continue
    best = best_plan(cells)
    proved = any(c["what"] == "bnb" and c["status"] == "optimal" for c in cells.values())
    print(f"| {A} | {K} | {s} | {best:.5f} | {'yes' if proved else 'no'} | {gap_of(bnb['root_bound'], best)} | "
          f"{gap_of(lp['bound'], best)} | "
          f"{lp['seconds']:.1f} s, {lp['iterations']} |")

print()
print("| aircraft | K | seed | limit | before: plan, bound (certified gap) | after: plan, bound (certified gap) | master's iterations |")
print("|---:|---:|---:|---:|---|---|---:|")
for (A, K, s), cells in sorted(by.items()):
    b = next((c for (lab, what, _), c in cells.items() if lab == "before" and what == "bnb"), None)
    a = next((c for (lab, what, _), c in cells.items() if lab == "after" and what == "bnb"), None)
    if b is None or a is None:
        continue
    f = lambda c: f"{c['objective']:.5f}, {c['bound']:.5f} ({100 * c['gap']:.1f} %)"  # noqa: E731
    it = (a.get("team_lp") or {}).get("iterations", "-")
    print(f"| {A} | {K} | {s} | {a['limit']:g} s | {f(b)} | {f(a)} | {it} |")
