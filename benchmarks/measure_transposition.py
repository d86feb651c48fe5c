"""A transposition bound for bnb's depth-first search (issue 24), measured and not kept: nodes with and without.

    python benchmarks/measure_transposition.py K SEED [CAP] [TIGHT]

When a node at state ``(k, v, h)`` with prefix value ``v_j`` and covered set ``C_j`` has been searched to the end,
every completion of it is worth at most the threshold ``t_j`` of that moment, so its best gain after ``k`` is at
most ``t_j - v_j``.  A later prefix reaching the same state with value ``v`` and covered set ``C`` is then worth at
most ``v + (t_j - v_j) + w((C_j \\ C) & R)``, ``R`` the elements some walk from ``(k, v)`` can still see (a walk
from there gains on ``C`` at most what it gains on ``C_j`` plus what ``C_j`` had and ``C`` has not).  With TIGHT
the last term is also capped by the pairwise DP from the state on the weights of ``(C_j \\ C) & R`` alone.  The
script runs the Python search (the compiled one's nodes) on the paper's graph after node fixing, keeping the last
CAP (default 8) entries per state, and prints the nodes, the checks, the prunings, and per step the median of the
bound's excess over the threshold, of the correction term and of ``v_j - v`` (all relative to the threshold).
"""
import sys
import time
from collections import deque

import numpy as np

from uavsearch.native.search import NEG, BranchAndBound, fix_nodes
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance


class TranspositionSearch(BranchAndBound):
    def __init__(self, problem, use_memo=True, cap=8, tight=False, **kw):
        super().__init__(problem, compiled=False, **kw)
        self.use_memo, self.cap, self.tight = use_memo, cap, tight
        self.memo, self.pruned, self.checks, self.log, self.ratios = {}, 0, 0, [], []
        n, nbr = self.bm.n, self.bm.nbr
        self.dist = np.full((n, n), 10**6, dtype=np.int64)
        for s in range(n):
            self.dist[s, s] = 0
            q = deque([s])
            while q:
                a = q.popleft()
                for b in nbr[a]:
                    if b >= 0 and self.dist[s, b] > self.dist[s, a] + 1:
                        self.dist[s, b] = self.dist[s, a] + 1
                        q.append(b)
        self.L = [L.tocsr() for L in problem.elements.location]
        self._reach = {}

    def reach(self, k, v):
        """The elements a node within ``t - k`` moves of ``v`` sees at some step ``t > k``."""
        if (k, v) not in self._reach:
            R = np.zeros(self.bm.E, dtype=bool)
            for t in range(k + 1, self.K + 1):
                R |= self.L[t - 1][:, self.dist[v] <= t - k].getnnz(axis=1) > 0
            self._reach[(k, v)] = R
        return self._reach[(k, v)]

    def _dp_on(self, idx, k, v, h):
        u = np.zeros(self.bm.E)
        u[idx] = self.w[idx]
        V, r = self.bm.value_to_go(u, k + 1)
        best = 0.0
        for v2, h2 in self.bm.moves(v, h):
            c = V[k + 1][v2, h2 if self.bm.fixed else 0]
            if c > NEG:
                best = max(best, r[k, v2] + c)
        return best

    def _node(self, path, value, k, v, h, cap=np.inf):
        on = self.use_memo and 0 < k < self.K
        key = (k, v, h if self.bm.fixed else 0)
        if on and self.memo.get(key):
            unc = self.counts == 0
            thr = self._threshold()
            self.checks += 1
            for vj, tj, idx, wj in self.memo[key]:
                delta = float(wj[unc[idx]].sum())
                if self.tight and value + delta + tj - vj > thr >= value + tj - vj:
                    dp = self._dp_on(idx[unc[idx]], k, v, h)
                    self.ratios.append(dp / max(delta, 1e-300))
                    delta = min(delta, dp)
                self.log.append((k, (value + delta + tj - vj - thr) / thr, delta / thr, (vj - value) / thr))
                if value + delta + tj - vj <= thr:
                    self.nodes += 1
                    self.pruned += 1
                    return
        super()._node(path, value, k, v, h, cap)
        if on:                                # searched to the end (a time-out raises past this)
            idx = np.flatnonzero((self.counts > 0) & self.reach(k, v))
            entries = self.memo.setdefault(key, [])
            entries.append((value, self._threshold(), idx, self.w[idx]))
            del entries[:-self.cap]


K, seed = int(sys.argv[1]), int(sys.argv[2])
cap = int(sys.argv[3]) if len(sys.argv) > 3 else 8
tight = len(sys.argv) > 4 and sys.argv[4] not in ("0", "")
p, _ = fix_nodes(build_problem(dense_instance(seed), K, dilated=False))
for use in (False, True):
    s = TranspositionSearch(p, use_memo=use, cap=cap, tight=tight)
    t = time.perf_counter()
    s.solve(1)
    print(f"K {K} seed {seed} transposition {use} cap {cap} tight {tight}: nodes {s.nodes}, checks {s.checks}, "
          f"pruned {s.pruned}, value {s.best_value:.6f}, {time.perf_counter() - t:.1f} s"
          + (f", DP / correction median {np.median(s.ratios):.2f}" if s.ratios else ""), flush=True)
    if use and s.log:
        a = np.array(s.log)
        for k in sorted(set(a[:, 0].astype(int))):
            b = a[a[:, 0] == k]
            print(f"  step {k}: {len(b)} comparisons, excess median {np.median(b[:, 1]):.3f} (min {b[:, 1].min():.3f}), "
                  f"correction median {np.median(b[:, 2]):.3f}, v_j - v median {np.median(b[:, 3]):.3f}")
