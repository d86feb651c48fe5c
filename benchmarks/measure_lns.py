"""The large-neighbourhood search measured for issue 10 (exists at this commit only; not kept, docs/decisions.md).

    python benchmarks/measure_lns.py K SEED WIDTH STRIDE
"""
import sys
import time

from uavsearch.problem import build_problem
from uavsearch.problem.kinematics import FIXED_WING_TURNS
from uavsearch.scenario import dense_instance
from uavsearch.solvers import lns
from uavsearch.solvers.bnb import BranchAndBound, _fix_nodes

K, seed, width, stride = (int(a) for a in sys.argv[1:5])
p, _ = _fix_nodes(build_problem(dense_instance(seed), K), FIXED_WING_TURNS)
bb = BranchAndBound(p)
t = time.perf_counter()
bb.prepare()
print("prepare", round(time.perf_counter() - t, 3), "incumbent", bb.best_value)
walk, stats = lns.improve(bb, bb.best_path, time.perf_counter() + 20, width, stride)
print(stats)
