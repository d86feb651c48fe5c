"""Tables of a ``measure_targets.py`` run: one row per group and process count (median, range, nodes, status).

    python benchmarks/summarize_targets.py RESULTS.jsonl [OUT.md]
"""
import json
import statistics
import sys
from collections import defaultdict

rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
groups = defaultdict(list)
for r in rows:
    if r["what"] == "search":
        groups[("search", r["K"], "compiled" if r["compiled"] else "python")].append(r)
    elif r["what"] == "team":
        groups[(f"team of {r.get('aircraft', 2)}", "dense", r["K"], r["threads"], r["limit"])].append(r)
    else:
        groups[("bnb", r["kind"], r["K"], r["threads"], r["limit"])].append(r)


def seconds(r):
    return r.get("build_seconds", 0.0) + r["solve_seconds"] if "solve_seconds" in r else r["seconds"]


def seeds(rs):
    s = sorted(r["seed"] for r in rs)
    return f"{s[0]}-{s[-1]}" if len(s) > 1 else str(s[0])


lines = ["| search | instances | K | processes | time limit | median | range | median nodes | statuses | "
         "median root gap | worst final gap |", "|---|---|---:|---:|---:|---:|---:|---:|---|---:|---:|"]
for key, rs in sorted(groups.items(), key=lambda kv: tuple(str(x) for x in kv[0])):
    if key[0] == "search":
        continue
    what, kind, K, th, lim = key
    t = [seconds(r) for r in rs]
    statuses = defaultdict(int)
    for r in rs:
        statuses[r["status"]] += 1
    root_gap = [r["root_bound"] / r["objective"] - 1 for r in rs if r.get("objective")]
    gaps = [r["gap"] for r in rs if r.get("gap") is not None]
    lines.append(f"| {what} | {kind} {seeds(rs)} | {K} | {th} | {lim:g} s | "
                 f"{statistics.median(t):.2f} s | {min(t):.2f}-{max(t):.2f} s | "
                 f"{statistics.median(r['nodes'] for r in rs):,.0f} | "
                 f"{', '.join(f'{n} {s}' for s, n in sorted(statuses.items()))} | "
                 f"{100 * statistics.median(root_gap):.1f} % | {100 * max(gaps):.2f} % |")
search = [(k, rs) for k, rs in groups.items() if k[0] == "search"]
if search:
    lines += ["", "| search loop | K | instances | median time | median nodes | median us per node |",
              "|---|---:|---|---:|---:|---:|"]
    for (_, K, how), rs in sorted(search, key=lambda kv: (kv[0][1], kv[0][2])):
        lines.append(f"| {how} | {K} | dense {seeds(rs)} | {statistics.median(r['seconds'] for r in rs):.3f} s | "
                     f"{statistics.median(r['nodes'] for r in rs):,.0f} | "
                     f"{statistics.median(r['us_per_node'] for r in rs):.0f} |")
text = "\n".join(lines) + "\n"
print(text)
if len(sys.argv) > 2:
    with open(sys.argv[2], "w") as f:
        f.write(text)
