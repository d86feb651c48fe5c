"""The table of docs/solvers.md ("Rank-1 cuts on element triples") from ``measure_team_cuts.py``'s records: each
bound above the team search's proved optimum (docs/results/team-lp.jsonl; for three aircraft, above the best plan
known, given as ``--best A/K/s=value``), the share of the master's gap the cuts close, and branch and price at the
same seconds.

    python benchmarks/summarize_team_cuts.py docs/results/team-cuts.jsonl docs/results/team-lp.jsonl [--best A3/K10/s0=0.68114]
"""
import json
import sys

rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
optima = {}
for line in open(sys.argv[2]):
    r = json.loads(line)
    if r.get("what") == "bnb" and r.get("status") == "optimal" and "/" in r["key"]:
        optima[f"A{r['aircraft']}/K{r['K']}/s{r['seed']}"] = r["objective"]
best = {k: float(v) for k, v in (a.split("=") for a in sys.argv[3:] if "=" in a)}
print("| aircraft | K | seed | reference | master without cuts | with the cuts (rounds, cuts) | share of the gap closed "
      "| seconds (pricing solves under cuts; all pricing s) | branch and price, same seconds |")
print("|---:|---:|---:|---|---:|---:|---:|---:|---:|")
for r in rows:
    inst = f"A{r['aircraft']}/K{r['K']}/s{r['seed']}"
    ref, what = (optima[inst], "optimum") if inst in optima else (best.get(inst, r["plan"]), "best plan known")
    above = [max(100 * (b / ref - 1), 0.0) + 0.0 for b in (r["without_cuts"], r["bound"], r["bp_bound"])]
    closed = (r["without_cuts"] - r["bound"]) / (r["without_cuts"] - ref) if r["without_cuts"] > ref else 0.0
    print(f"| {r['aircraft']} | {r['K']} | {r['seed']} | {what} {ref:.5f} | {above[0]:.2f} % | {above[1]:.2f} % "
          f"({len(r['rounds'])}, {r['cuts']}) | {100 * closed:.0f} % | {r['seconds']:.1f} "
          f"({r['pricing'].get('cut_solves', 0)}, {r['pricing']['seconds']:.1f}) | {above[2]:.2f} % ({r['bp_nodes']} nodes) |")
