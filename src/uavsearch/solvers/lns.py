"""Large-neighbourhood search on bnb's incumbent: a window of steps re-optimised exactly, the rest kept.

For a walk ``W`` and a window of steps ``a..b``, the neighbourhood is every feasible walk that agrees with ``W``
outside the window.  It is searched exactly by bnb's compiled search (:class:`~uavsearch.solvers.bnb.
CompiledSearch`) on a mask of the states: at every step outside the window only ``W``'s node is alive, so the
longest-path bound is tight on the fixed steps and the search branches inside the window only, where the
turn rule at both ends is the search's own.  Windows slide over the walk; a better walk replaces ``W`` at
once, and passes repeat until one finds nothing (a walk no window of that width improves) or the time is up.

The start waypoint stays where it is (a free start's first step is inside the first window's reach through
the second waypoint onwards).  It is a heuristic for the incumbent: it changes which walk bnb starts from,
never what bnb proves.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..problem.bounds import NEG
from ..problem.kinematics import NO_HEADING
from .parallel_bnb import SearchTimeout

#: Steps re-optimised at once, and the windows' stride: dense K = 30, 10 s: see docs/solvers.md.
WIDTH, STRIDE = 10, 3


@dataclass
class LNSStats:
    seconds: float = 0.0
    nodes: int = 0
    windows: int = 0
    improvements: int = 0
    passes: int = 0
    start_value: float = NEG
    value: float = NEG


class _WindowSearch:
    """What :meth:`CompiledSearch.run` asks of its caller, for one window: the clock, the incumbent value to
    beat (the current walk's), the tolerances and the node count."""

    shared = None

    def __init__(self, deadline: float | None, value: float, eps: float) -> None:
        self.deadline, self.best_value, self.eps = deadline, value, eps
        self.rel_gap, self.nodes, self.pending = 0.0, 0, []
        self.walk = None

    def _expired(self) -> bool:
        return self.deadline is not None and time.perf_counter() > self.deadline

    def offer(self, value: float, walk) -> None:
        if value > self.best_value:
            self.best_value, self.walk = value, walk


def improve(bb, walk: list[tuple[int, int]], deadline: float | None = None, width: int = WIDTH,
            stride: int = STRIDE) -> tuple[list[tuple[int, int]], LNSStats]:
    """The walk after window passes of the large-neighbourhood search, and what it took (``bb`` is a
    :class:`~uavsearch.solvers.bnb.BranchAndBound` with the compiled search)."""
    from .bnb import CompiledSearch

    t0 = time.perf_counter()
    bm, K = bb.bm, bb.K
    stats = LNSStats(start_value=bm.path_value(walk))
    stats.value = stats.start_value
    if not walk or len(walk) < 3:
        return walk, stats
    base = bm.kernel_arrays()["alive_pen"]
    mask = base.copy()
    search = CompiledSearch(bm, alive_pen=mask)
    counts = np.zeros(bm.E, dtype=np.int32)
    free = bb.p.start_nodes is None
    sk, sv, sh = bb._start_arrays()
    los = list(range(1, max(K - width + 1, 1) + 1, stride))
    if los[-1] != max(K - width + 1, 1):
        los.append(max(K - width + 1, 1))               # the last window ends at step K
    try:
        while True:
            stats.passes += 1
            improved = False
            for a in los:
                b = min(a + width - 1, K)
                k1 = walk[0][0]
                if not free:                            # the start state at step 0: the walk has steps 1..K
                    roots = [(np.inf, int(sk[0]), int(sv[0]), int(sh[0]))]
                elif a <= k1:                           # a window over the start: every start up to step b
                    sel = np.flatnonzero(sk <= b)
                    roots = [(np.inf, int(sk[i]), int(sv[i]), int(sh[i])) for i in sel]
                else:                                   # the start stays
                    roots = [(np.inf, k1, walk[0][1], NO_HEADING if bm.fixed else 0)]
                np.copyto(mask, base)
                for k, v in walk:
                    if k >= 1 and not a <= k <= b:
                        keep = mask[k - 1, v].copy()
                        mask[k - 1] = NEG
                        mask[k - 1, v] = keep
                ws = _WindowSearch(deadline, stats.value, bb.eps)
                counts[:] = 0
                search.run(ws, roots, counts, bb.w, 0.0, ws.offer)
                stats.nodes += ws.nodes
                stats.windows += 1
                if ws.walk is not None and ws.best_value > stats.value + bb.eps:
                    walk = [(int(k), int(v)) for k, v in ws.walk if k >= 1]
                    stats.value = bm.path_value(walk)
                    stats.improvements += 1
                    improved = True
            if not improved:
                break
    except SearchTimeout:
        pass
    stats.seconds = time.perf_counter() - t0
    return walk, stats


__all__ = ["LNSStats", "STRIDE", "WIDTH", "improve"]
