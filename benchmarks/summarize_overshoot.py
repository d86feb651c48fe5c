"""The overshoot tables of the report (issue 23) from ``measure_overshoot.py``'s records.

    python benchmarks/summarize_overshoot.py docs/results/overshoot.jsonl [LABEL]

One table per limit T: a row per backend and formulation, a column per K with the wall time the parent process saw
and, in brackets, the result's build + solve seconds (what ``--time-limit`` bounds); a run that proved its walk
optimal before the limit says so.  The last column checks the promise: build + solve within T + max(5 s, 5 % of T)
on every K.
"""
import json
import sys
from collections import defaultdict

path = sys.argv[1]
label = sys.argv[2] if len(sys.argv) > 2 else "after"
rows = [json.loads(line) for line in open(path) if line.strip()]
rows = [r for r in rows if r["label"] == label]
by_limit: dict = defaultdict(dict)
for r in rows:
    by_limit[float(r["limit"])][(r["solver"], r["formulation"], int(r["K"]))] = r
order = ["bnb", "highs", "scip", "cpsat", "cvxpy", "gurobi"]
forms = ["native", "paper-corrected", "flow", "flow-fixed"]
for T in sorted(by_limit):
    cells = by_limit[T]
    Ks = sorted({k for _, _, k in cells})
    slack = max(5.0, 0.05 * T)
    print(f"\nLimit {T:g} s (the promise: build + solve within {T + slack:g} s)\n")
    print("| backend | formulation | " + " | ".join(f"K = {k}: wall s (build + solve s)" for k in Ks) + " | kept |")
    print("|---|---|" + "---:|" * len(Ks) + "---|")
    pairs = sorted({(s, f) for s, f, _ in cells}, key=lambda p: (order.index(p[0]) if p[0] in order else 99,
                                                                  forms.index(p[1]) if p[1] in forms else 99))
    for s, f in pairs:
        out, kept = [], True
        for k in Ks:
            r = cells.get((s, f, k))
            if r is None:
                out.append("")
                continue
            used = (r.get("build_seconds") or 0.0) + (r.get("solve_seconds") or 0.0)
            kept &= r.get("exit") == 0 and used <= T + slack
            note = "" if r.get("termination") == "time_limit" else f", {r.get('status')}"
            out.append(f"{r['wall_seconds']:.1f} ({used:.1f}{note})")
        print(f"| {s} | {f} | " + " | ".join(out) + f" | {'yes' if kept else 'NO'} |")
