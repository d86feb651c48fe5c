"""The team's master (``native/team_lp.py``) with other options for its pricing solves (issue 24): one run of
``team_lp_bound`` to convergence from the ascent's plan, on a dense instance (fixed wings, free starts, the paper's
graph), as a JSON line on stdout (append it to ``docs/results/team-pricing.jsonl``).

    python benchmarks/measure_team_pricing.py AIRCRAFT K SEED '{"greedy_starts": 16}' [SMOOTHING]

The options update ``team_lp.PRICING_OPTIONS`` (bnb's keyword arguments in pricing) for this run; SMOOTHING is
Wentges' (default ``defaults.TEAM_SMOOTHING``).
"""
import json
import sys
import time

import uavsearch.native.team_lp as team_lp
from uavsearch.defaults import TEAM_SMOOTHING
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.team import ascent, sequential, solve_team

A, K, seed = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
options = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
smoothing = float(sys.argv[5]) if len(sys.argv) > 5 else TEAM_SMOOTHING
team_lp.PRICING_OPTIONS.update(options)
solve_team(build_team(dense_instance(0), [Platform()] * 2, 3, dilated=False), "bnb")   # kernels loaded first
team = build_team(dense_instance(seed), [Platform()] * A, K, dilated=False)
seq = sequential(team)
walks, value, rounds = ascent(team, seq.walks)
plan = [[(wp.k, m.index_of(wp.node)) for wp in w.waypoints] for m, w in zip(team.members, walks)]
t = time.perf_counter()
r = team_lp.team_lp_bound(team, plan=plan, smoothing=smoothing)
print(json.dumps({"aircraft": A, "K": K, "seed": seed, "pricing_options": team_lp.PRICING_OPTIONS, "smoothing": smoothing,
                  "seconds": round(time.perf_counter() - t, 2), "iterations": r.iterations, "columns": r.columns,
                  "pricing": r.pricing, "bound": r.bound, "converged": r.converged}), flush=True)
