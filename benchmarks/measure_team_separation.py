"""What separation is worth to a team (issue 24): the proved team optimum with and without separation (no two
aircraft at one (step, node)), on the paper's dense instances (fixed wings, free starts, the paper's graph), one run
at a time.

    python benchmarks/measure_team_separation.py OUT.jsonl AIRCRAFT K[,K...] SEED[,SEED...] LIMIT

The team's master and its branch and price relax separation (``native/team_bp.py`` closes on the optimum without
it), so the difference between the two optima is the part of their gap that rows over (step, node) pairs, and
subset-row cuts on them, could ever close; the rest is the overlap of the members' walks.  A line already in OUT is
not run again.
"""
import sys
import time

from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.result import SolveOptions
from uavsearch.solvers.team import solve_team

from resumable import done_keys, record          # the measure_*.py scripts' shared record (benchmarks/)

out, A = sys.argv[1], int(sys.argv[2])
Ks = [int(x) for x in sys.argv[3].split(",")]
seeds = [int(x) for x in sys.argv[4].split(",")]
limit = float(sys.argv[5])
done = done_keys(out)
solve_team(build_team(dense_instance(0), [Platform()] * 2, 3, dilated=False), "bnb")   # kernels loaded first
for K in Ks:
    for s in seeds:
        for separation in (True, False):
            key = f"A{A}/K{K}/s{s}/separation={separation}"
            if key in done:
                continue
            team = build_team(dense_instance(s), [Platform()] * A, K, dilated=False, separation=separation)
            t = time.perf_counter()
            r = solve_team(team, "bnb", options=SolveOptions(time_limit=limit))
            record(out, {"key": key, "aircraft": A, "K": K, "seed": s, "separation": separation, "limit": limit,
                         "status": r.status.value, "objective": r.objective, "bound": r.bound, "nodes": r.nodes,
                         "seconds": time.perf_counter() - t})
