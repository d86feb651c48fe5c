"""Tables of ``measure_table1_fixed.py`` records: per solver, type and K, how many instances were proved within the
limit (wall seconds, the fixing included), the seconds, the pairs kept and the fixing's and the solver's seconds.
It reads ``measure_fixing_elementary.py``'s records too (HiGHS at 60 s, which they do not record).

    python benchmarks/summarize_table1_fixed.py RECORDS.jsonl [RECORDS.jsonl ...]
"""
import collections
import json
import statistics as st
import sys

rows = [json.loads(line) for path in sys.argv[1:] for line in open(path) if line.strip()]
for r in rows:
    r.setdefault("solver", "highs")
    r.setdefault("time_limit", 60.0)
groups = collections.defaultdict(list)
for r in rows:
    groups[(r["formulation"], r["solver"], r["time_limit"], r["kind"], r["K"])].append(r)
print("| formulation | solver | type | K | instances | proved within the limit | seconds: median (max) | pairs kept: "
      "median (max) | fixing s: median | solver s: median (max) |")
print("|---|---|---|---:|---:|---:|---|---|---:|---|")
for (form, solver, limit, kind, K), v in sorted(groups.items()):
    ok = sum(r["status"] == "optimal" and r["seconds"] <= limit for r in v)
    s = [r["seconds"] for r in v]
    pk = [r["pairs_kept"] for r in v]
    sv = [r["solve_seconds"] for r in v]
    print(f"| `{form}` | {solver} | {kind} | {K} | {len(v)} | {ok} | {st.median(s):.2f} ({max(s):.2f}) | "
          f"{st.median(pk):.0f} ({max(pk)}) | {st.median(r['fixing_seconds'] for r in v):.2f} | "
          f"{st.median(sv):.2f} ({max(sv):.2f}) |")
missed = [r for r in rows if not (r["status"] == "optimal" and r["seconds"] <= r["time_limit"])]
for r in missed:
    print(f"not proved within {r['time_limit']:g} s: {r['solver']} {r['kind']} K = {r['K']} seed {r['seed']}: "
          f"{r['status']}, {r['seconds']:.2f} s")
