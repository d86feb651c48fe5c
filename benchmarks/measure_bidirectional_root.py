"""The element-memory DP from both ends at bnb's root (issue 24): its bound against the priced pairwise one.

    python benchmarks/measure_bidirectional_root.py K SEED LABELS WORDS ITERATIONS [OPTIMUM]

Dense instance, free start, the paper's graph after node fixing, bnb's root prices and incumbent; prints the
bound, the memory, the labels and merges of each side and the seconds, then the DSSR history (memory size, bound,
seconds, merges and labels of each side).  Gaps are above OPTIMUM when given, else above bnb's root incumbent.
"""
import sys

from uavsearch.native.bidirectional import BidirectionalBound
from uavsearch.native.search import BranchAndBound, fix_nodes, search_problem
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

K, seed, labels, words, iterations = (int(a) for a in sys.argv[1:6])
opt = float(sys.argv[6]) if len(sys.argv) > 6 else None
search_problem(build_problem(dense_instance(0), 8, dilated=False))          # the kernels loaded first
p, _ = fix_nodes(build_problem(dense_instance(seed), K, dilated=False))
s = BranchAndBound(p)
s.prepare()
ref = opt or s.best_value
print(f"n {p.n} E {s.bm.E} priced root bound {s.root_bound:.5f} ({100 * (s.root_bound / ref - 1):.2f} %), "
      f"incumbent {s.best_value:.5f}")
res = BidirectionalBound(s.bm, p, labels, words).dssr(s.w, s.lam, iterations=iterations, lb=s.best_value)
print(f"bidirectional, k_mid {res.k_mid}: bound {res.bound:.5f} ({100 * (res.bound / ref - 1):.2f} %), memory "
      f"{res.memory.size}, {res.iterations} iterations, labels {res.labels}, merges {res.merges}, pruned {res.pruned}, "
      f"{res.seconds:.1f} s, best walk {res.best_walk_value:.5f}")
for h in res.history:
    print("  ", h[0], f"{h[1]:.5f}", f"{h[2]:.1f}", h[3:])
