"""How much rank-1 Chvatal-Gomory cuts on element triples could take off the team's set-packing master.

The master (``native/team_lp.py``) has the coverage rows ``y_e - sum_W a_eW x_W <= 0`` and ``y_e <= 1``.  Half of each
for the three elements of a triple ``T``, rounded down (``y`` and ``x`` are integers in a plan), is the valid cut::

    sum_{e in T} y_e <= 1 + sum_W ceil(|W & T| / 2) x_W

(a plan whose walks touching ``T`` see at most two of its elements each needs two of them to see all three).  This
script converges the master by column generation (bnb pricing, the ascent's plan as the first columns), then adds the
most violated triples round after round to the *restricted* master (its columns fixed, no pricing under the cuts)
until none is violated.  The value it reaches is therefore not a bound: it is the least the cuts could give, since
pricing under them can only add columns and raise the master again.

    python benchmarks/measure_team_rank1_cuts.py AIRCRAFT K SEED ROUNDS

Prints one line per round (cuts, the restricted master's value above the plan).  The master, its cut rows and the
separation are the package's own (``native/team_cuts.py``: ``CutMaster``, ``separate``); ``team_cut_bound`` there
prices under the cuts, ``measure_team_cuts.py`` measures that.
"""
import sys

import numpy as np

from uavsearch.native.team_cuts import CutMaster, separate
from uavsearch.native.team_lp import groups_of, team_lp_bound
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.team import ascent, sequential

A, K, seed, rounds = (int(a) for a in sys.argv[1:5])
team = build_team(dense_instance(seed), [Platform()] * A, K, dilated=False)
walks, plan, _ = ascent(team, sequential(team, None, None).walks, None, block=1)
res = team_lp_bound(team, plan=team.paths(walks))
master = CutMaster(np.asarray(team.weights, dtype=np.float64), [len(g) for g in groups_of(team)])
for gi, idx, walk in res.columns_found:
    idx = np.asarray(idx)
    master.add(gi, tuple(walk), idx, np.ones(idx.size), list(walk))
print(f"plan {plan:.5f} master {res.bound:.5f} ({100 * (res.bound / plan - 1):.2f} % above) columns {master.size}",
      flush=True)
value, _, x = master.solve()
for rd in range(rounds):
    use = separate(master, x)
    if not use:
        print("no violated triple")
        break
    for T in use:
        master.add_cut(T)
    value, _, x = master.solve()
    print(f"round {rd}: {len(master.cuts)} cuts, restricted master {value:.5f} ({100 * (value / plan - 1):.2f} % above "
          f"the plan)", flush=True)
