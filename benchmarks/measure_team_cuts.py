"""Rank-1 cuts on element triples in the team's master (``native/team_cuts.py``), on and off, on the paper's dense
instances (fixed wings, free starts, the paper's graph), one instance at a time (issue 24, "SR cuts on/off").

    python benchmarks/measure_team_cuts.py OUT.jsonl AIRCRAFT K[,K...] SEED[,SEED...] ROUNDS [LIMIT]

Per instance: the sequential plan and the coordinate ascent on it (the plan), then ``team_cut_bound`` with ROUNDS
rounds (within LIMIT seconds, none by default): the master's bound without cuts, the bound after each round (cuts
added, the restricted master with them, the bound after pricing under them, iterations, seconds, pricing solves
under cuts), and last branch and price (``team_bp_bound``) given the same seconds as the whole cut run, for the
comparison at equal time.  A line already in OUT is not run again.  Gaps are read against the team search's proved
optima (docs/results/team-lp.jsonl) in docs/solvers.md.
"""
import sys
import time

from uavsearch.native.team_bp import team_bp_bound
from uavsearch.native.team_cuts import team_cut_bound
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.team import ascent, sequential, solve_team

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out, A = sys.argv[1], int(sys.argv[2])
Ks = [int(x) for x in sys.argv[3].split(",")]
seeds = [int(x) for x in sys.argv[4].split(",")]
rounds = int(sys.argv[5])
limit = float(sys.argv[6]) if len(sys.argv) > 6 else None
done = done_keys(out)
solve_team(build_team(dense_instance(0), [Platform()] * 2, 3, dilated=False), "bnb")   # kernels loaded first
for K in Ks:
    for s in seeds:
        key = f"A{A}/K{K}/s{s}/cuts{rounds}"
        if key in done:
            continue
        team = build_team(dense_instance(s), [Platform()] * A, K, dilated=False)
        t = time.perf_counter()
        walks, plan, _ = ascent(team, sequential(team, None, None).walks, None, block=1)
        t_plan = time.perf_counter() - t
        paths = team.paths(walks)
        r = team_cut_bound(team, plan=paths, rounds=rounds, time_limit=limit)
        t = time.perf_counter()
        bp = team_bp_bound(team, plan=paths, time_limit=r.seconds)
        t_bp = time.perf_counter() - t
        record(out, {"key": key, "aircraft": A, "K": K, "seed": s, "rounds_asked": rounds, "limit": limit,
                     "plan": plan, "plan_seconds": t_plan, "without_cuts": r.without_cuts, "bound": r.bound,
                     "lp": r.lp_value, "converged": r.converged, "cuts": len(r.cuts), "columns": r.columns,
                     "seconds": r.seconds, "pricing": r.pricing, "rounds": r.rounds,
                     "bp_bound": bp.bound, "bp_seconds": t_bp, "bp_nodes": bp.nodes})
