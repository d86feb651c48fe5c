"""Branch and price on the team's master (issue 24, ``native/team_bp.py``) against the master alone, on the paper's
dense instances (fixed wings, free starts, the paper's graph), one run at a time.

    python benchmarks/measure_team_bp.py OUT.jsonl AIRCRAFT K[,K...] SEED[,SEED...] LIMIT[,LIMIT...] [LABEL [BRANCHING]]

Per instance: the sequential plan and the coordinate ascent on it (the plan certified), the master to convergence
(its bound and seconds), then the tree within each LIMIT (the plan's time included): its bound, root bound, nodes
processed and left open, leaves, depth, whether it closed, pricing solves, how it branched.  BRANCHING is the tree's
(``group``, the default, or ``member``; ``native.team_bp.BRANCHINGS``).  A line already in OUT is not run again.
Gaps are read against the best plan known (``summarize_team_bp.py``, with the team bnb's proved optima of
docs/results/team-lp.jsonl).
"""
import sys
import time

from uavsearch.native.team_bp import team_bp_bound
from uavsearch.native.team_lp import team_lp_bound
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.team import ascent, sequential, solve_team

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out, A = sys.argv[1], int(sys.argv[2])
Ks = [int(x) for x in sys.argv[3].split(",")]
seeds = [int(x) for x in sys.argv[4].split(",")]
limits = [float(x) for x in sys.argv[5].split(",")]
label = sys.argv[6] + "/" if len(sys.argv) > 6 and sys.argv[6] else ""
branching = sys.argv[7] if len(sys.argv) > 7 else "group"
done = done_keys(out)
solve_team(build_team(dense_instance(0), [Platform()] * 2, 3, dilated=False), "bnb")   # kernels loaded first
for K in Ks:
    for s in seeds:
        team = build_team(dense_instance(s), [Platform()] * A, K, dilated=False)
        keys = [f"{label}A{A}/K{K}/s{s}/bp{lim:g}" for lim in limits]
        if all(k in done for k in keys):
            continue
        t = time.perf_counter()
        seq = sequential(team)
        walks, value, rounds = ascent(team, seq.walks)
        t_plan = time.perf_counter() - t
        plan = [[(wp.k, m.index_of(wp.node)) for wp in w.waypoints] for m, w in zip(team.members, walks)]
        t = time.perf_counter()
        lp = team_lp_bound(team, plan=plan)
        t_lp = time.perf_counter() - t
        for lim, key in zip(limits, keys):
            if key in done:
                continue
            t = time.perf_counter()
            r = team_bp_bound(team, plan=plan, time_limit=max(lim - t_plan, 0.1), branching=branching)
            record(out, {"key": key, "label": label.rstrip("/"), "aircraft": A, "K": K, "seed": s, "limit": lim,
                         "sequential": seq.objective, "plan": value, "plan_seconds": t_plan,
                         "master_bound": lp.bound, "master_seconds": t_lp, "bound": r.bound,
                         "root_bound": r.root_bound, "closed": r.converged, "nodes": r.nodes, "open": r.open,
                         "leaves": r.leaves, "depth": r.depth, "iterations": r.iterations, "columns": r.columns,
                         "pricing": r.pricing, "branching": branching,
                         "branchings": r.branchings, "seconds": time.perf_counter() - t + t_plan,
                         "trace": r.trace[-40:]})
            print(key, f"plan {value:.6f} master {lp.bound:.6f} ({t_lp:.1f} s) tree {r.bound:.6f} "
                       f"nodes {r.nodes} open {r.open} depth {r.depth} closed {r.converged}", flush=True)
