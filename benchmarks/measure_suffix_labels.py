"""Measured and not kept (issue 24): the element-memory DP's labels at one step as a completion bound inside bnb.

    python benchmarks/measure_suffix_labels.py K SEED L0 LABELS WORDS [ITERATIONS]

The labels of the element-memory DP (``native/elementary.py``) are computed once, for the last ``L0`` steps (from
k* = K - L0), with bnb's root prices and its incumbent as ``lb``; the memory set grows DSSR-style by the elements
that the label walks of the four best states (by their through bound) count twice.  In the Python search, a node
at step k* with prefix P is bounded by

    value(P) + sum_{e uncovered} (w_e - x_e) + max_L [value(L) - w(mem(L) & cov(P))]

(each label's remembered elements that the prefix already covered are taken off; valid for merged labels too,
whose memory is the intersection) and pruned when that cannot beat the incumbent.  Prints the search without and
with it: nodes, checks at step k*, prunes, caps and seconds (the Python search: compare nodes, not seconds).
Dense instance, free start, after node fixing.
"""
import sys
import time

import numpy as np

from uavsearch.native.elementary import ElementaryBound
from uavsearch.native.search import BranchAndBound, fix_nodes
from uavsearch.problem import build_problem
from uavsearch.scenario import dense_instance

K, seed, L0, labels, words = (int(x) for x in sys.argv[1:6])
iterations = int(sys.argv[6]) if len(sys.argv) > 6 else 12
problem, _ = fix_nodes(build_problem(dense_instance(seed), K))
kstar = K - L0


class SuffixLabels(BranchAndBound):
    """bnb's Python search with the label bound at step k* (``eb`` set) or without it."""

    eb = None
    checks = prunes = caps = 0

    def _node(self, path, value, k, v, h, cap=np.inf):
        if self.eb is not None and k == kstar and k < self.K:
            self.checks += 1
            eb, hs = self.eb, (h if self.bm.fixed else 0)
            c = eb.lab_cnt[k, v, hs]
            const = float(((self._uncovered() > 0) * self.xw).sum())
            b = self.lb_labels
            if c:
                bits = np.unpackbits(eb.lab_mem[k, v, hs, :c, :].view(np.uint8).reshape(c, -1), axis=1,
                                     bitorder="little")[:, :eb.capacity]
                covered = np.zeros(eb.capacity)
                covered[:eb.memory.size] = (self.counts[eb.memory] > 0) * self.w[eb.memory]
                b = max(b, value + const + float((eb.lab_val[k, v, hs, :c] - bits @ covered).max()))
            if b <= self._threshold():
                self.prunes += 1
                self.nodes += 1
                return
            if b < cap:
                self.caps += 1
                cap = b
        return super()._node(path, value, k, v, h, cap)

    def suffix_labels(self) -> str:
        """The labels from step k* on, their memory grown DSSR-style; returns what they cost."""
        t = time.perf_counter()
        bm, w = self.bm, self.w
        eb = ElementaryBound(bm, labels=labels, words=words, problem=problem)
        lam = self.lam if self.use_prices else w
        memory = np.zeros(0, dtype=np.int64)
        for _ in range(iterations):
            xe = np.array(lam, dtype=float)
            xe[memory] = w[memory]
            eb.evaluate(w, xe, memory, kstar, lb=self.best_value)
            have = np.arange(eb.L)[None, None, :] < eb.lab_cnt[kstar][..., None]
            V = np.where(have, eb.lab_val[kstar], -np.inf)
            T = eb.pre[kstar] + V.max(axis=2) + eb.const          # the through bound of each state at step k*
            grown: list[int] = []
            for flat in np.argsort(-T.ravel())[:4]:
                v, hs = np.unravel_index(flat, T.shape)
                if not np.isfinite(T[v, hs]) or T[v, hs] <= self.best_value:
                    continue
                runs = bm.runs(eb.walk(kstar, int(v), int(hs), int(V[v, hs].argmax())))
                score = np.where(runs >= 2, np.clip(xe, 0, w) * (runs - 1), 0.0)
                score[memory] = 0.0
                score[grown] = 0.0
                cand = np.flatnonzero(score > 0)
                grown += cand[np.argsort(-score[cand])][:4].tolist()
            room = eb.capacity - memory.size
            if not grown or room <= 0:
                break
            memory = np.concatenate([memory, np.array(grown[:room], dtype=np.int64)])
        xe = np.array(lam, dtype=float)
        xe[memory] = w[memory]
        eb.evaluate(w, xe, memory, kstar, lb=self.best_value)
        self.eb, self.xw, self.lb_labels = eb, w - np.clip(xe, 0, w), self.best_value
        return (f"memory {memory.size}, merges {eb.stats[1]}, most labels {eb.stats[2]}, "
                f"{time.perf_counter() - t:.2f} s")


for use in (False, True):
    bb = SuffixLabels(problem, compiled=False)
    t = time.perf_counter()
    roots = bb.prepare()
    note = bb.suffix_labels() if use else "off"
    bb.search_roots(roots)
    print(f"K={K} seed={seed} L0={L0} labels: {note}; best {bb.best_value:.6f}, nodes {bb.nodes}, checks {bb.checks}, "
          f"prunes {bb.prunes}, caps {bb.caps}, {time.perf_counter() - t:.1f} s", flush=True)
