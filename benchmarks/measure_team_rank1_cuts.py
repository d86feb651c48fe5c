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

Prints one line per round (cuts, the restricted master's value above the plan).
"""
import sys

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from uavsearch.native.team_lp import groups_of, team_lp_bound
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, dense_instance
from uavsearch.solvers.team import ascent, sequential

#: the heaviest covered elements the triples are drawn from, and the cuts added per round (each element in at most
#: three of them)
CANDIDATES, PER_ROUND, PER_ELEMENT = 150, 100, 3

A, K, seed, rounds = (int(a) for a in sys.argv[1:5])
team = build_team(dense_instance(seed), [Platform()] * A, K, dilated=False)
walks, plan, _ = ascent(team, sequential(team, None, None).walks, None, block=1)
res = team_lp_bound(team, plan=team.paths(walks))
w = np.asarray(team.weights)
E, cols, groups = w.size, res.columns_found, groups_of(team)
cover = np.zeros((len(cols), E), dtype=np.int64)           # cover[c, e]: column c sees element e
for c, (_, idx, _) in enumerate(cols):
    cover[c, np.asarray(idx)] = 1
group = np.array([c[0] for c in cols])
print(f"plan {plan:.5f} master {res.bound:.5f} ({100 * (res.bound / plan - 1):.2f} % above) columns {len(cols)}",
      flush=True)


def restricted(cuts):
    """The master over the columns found, with the cuts: ``(value, y, x)``."""
    C = len(cols)
    rows = [sp.hstack([sp.identity(E), -sp.csr_matrix(cover.T.astype(float))])]
    for T in cuts:
        row = np.zeros(E + C)
        row[list(T)] = 1.0
        row[E:] = -((cover[:, list(T)].sum(1) + 1) // 2)
        rows.append(sp.csr_matrix(row))
    eq = np.zeros((len(groups), E + C))
    for gi in range(len(groups)):
        eq[gi, E + np.flatnonzero(group == gi)] = 1.0
    r = linprog(np.concatenate([-w, np.zeros(C)]), A_ub=sp.vstack(rows).tocsr(),
                b_ub=np.concatenate([np.zeros(E), np.ones(len(cuts))]), A_eq=eq,
                b_eq=np.array([len(g) for g in groups], dtype=float), bounds=[(0, 1)] * E + [(0, None)] * C,
                method="highs")
    return -r.fun, r.x[:E], r.x[E:]


def violated(y, x):
    """``[(violation, triple)]`` over the triples of the heaviest covered elements, most violated first."""
    cand = np.flatnonzero(y > 1e-6)
    cand = cand[np.argsort(-(w[cand] * y[cand]))][:CANDIDATES]
    a = cover[:, cand]
    found = []
    for i in range(cand.size):
        for j in range(i + 1, cand.size):
            count = (a[:, i] + a[:, j])[:, None] + a[:, j + 1:]
            viol = y[cand[i]] + y[cand[j]] + y[cand[j + 1:]] - 1 - (x[:, None] * ((count + 1) // 2)).sum(0)
            found += [(viol[t], (int(cand[i]), int(cand[j]), int(cand[j + 1 + t]))) for t in np.flatnonzero(viol > 1e-4)]
    return sorted(found, reverse=True)


cuts = []
value, y, x = restricted(cuts)
for rd in range(rounds):
    found = violated(y, x)
    use, per = [], {}
    for _, T in found:
        if all(per.get(e, 0) < PER_ELEMENT for e in T):
            use.append(T)
            for e in T:
                per[e] = per.get(e, 0) + 1
        if len(use) >= PER_ROUND:
            break
    if not use:
        print("no violated triple")
        break
    cuts += use
    value, y, x = restricted(cuts)
    print(f"round {rd}: {len(found)} violated (max {found[0][0]:.3f}), {len(cuts)} cuts, restricted master "
          f"{value:.5f} ({100 * (value / plan - 1):.2f} % above the plan)", flush=True)
