"""The element-memory DP from both ends: forward labels from the roots and backward labels from ``K``, joined at a
middle step.

The backward label DP of :mod:`.elementary` pays each remembered element once along a *suffix*; over a whole
horizon its labels stop fitting in their states (from K = 14-16 on dense maps they merge and forget).  Here a
walk is cut at the middle step ``k_mid``: a **forward label** at state ``(k, v, h)`` stands for a prefix (from a root
to the state, step ``k``'s own waypoint included) and a **backward label** (:mod:`.elementary`, run only down to
``k_mid``) for a suffix (steps ``k_mid + 1 .. K``).  Each half spans about ``K / 2`` steps, where the labels
still fit.  With prices ``0 <= x <= u`` outside the memory set ``C`` and its elements at their price ``x_e``::

    value(f) = sum_{e not in C} x_e runs_e(prefix) + sum_{e in C} x_e [the prefix sees e],  M_f = C & seen(prefix)

and a forward label extends by the move ``(k, v) -> (k + 1, v')`` with ``r_x(k+1, v') - ov_x(k, v -> v')`` plus the
memory elements that ``v'`` sees at ``k + 1``, ``v`` did not see at ``k`` and the label does not remember (the
mirror of the backward rule).  **The join**: for every walk through ``(k_mid, s)``::

    cov_u(W) <= sum_{e not in C} (u_e - x_e) + value(f) + value(b) - x(M_f & M_b)

since a remembered element that both halves see is paid by both and taken off once, and every element the walk
sees is paid at least once (:mod:`.elementary`'s argument on each half).  The bound is the largest join over the
states at ``k_mid``, and the backward roots after ``k_mid`` (walks that start later never reach ``k_mid``).

**Dominance and merging** are :mod:`.elementary`'s rules, and they stay valid for joins: if ``a`` dominates ``b``
(``value_a - x(M_a - M_b) >= value_b``), then for every label ``c`` of the other side ``value_b - x(M_b & M_c)
<= value_a - x(M_a & M_c)``, because ``M_a & M_c`` lies in ``(M_a - M_b) | (M_b & M_c)``; a merged label (the larger
value, the intersection of the memories) takes off less.  Memory bits no suffix from a forward label's state can see
again are cleared (exact: no backward label there holds them).

**Pruning by a known walk** (``lb``): a backward label by the pairwise prefix bound into its state (as in
:mod:`.elementary`), a forward label by a completion bound: the pairwise DP from its state to ``k_mid`` seeded by
the best backward label of each middle state.  The bound reported is then ``max(join, lb)``.

**DSSR**: the memory grows by the elements the joined maximiser is credited beyond their value, as in
:meth:`~.elementary.ElementaryBound.dssr`; every iteration's bound is valid and the least is kept.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import elementary
from .bounds import prefix_bounds
from .elementary import (_DEBRUIJN_TABLE, DSSR_ITERATIONS, GROW, LABEL_BYTES, ElementaryBound, best_labels, coverage,
                         grown_memory, root_states)
from .jit import load

NEG = -np.inf
#: middle states whose best join's walk each DSSR round evaluates as a candidate incumbent
JOIN_WALKS = 32

# the label rules are the backward DP's own (:func:`.elementary._insert`, :func:`.elementary._wsum`): bound to its
# compiled helpers when the kernels load (:func:`kernels`)
_wsum = elementary._wsum
_insert = elementary._insert


# -- the kernels (compiled by numba on first use) -----------------------------------------------------------

def forward_dp(K, n, H, fixed, nbr, allowed, alive_pen, r, ov, cptr, cbit, cw, cmask, relf, k_mid, table,
               rk, rv, rh, suf, lb, lab_val, lab_mem, lab_cnt, lab_slot, lab_idx, mem, stats):
    """The forward label DP, steps ``0 .. k_mid``: labels of every state into ``lab_*`` (see the module); the
    roots ``(rk, rv, rh)`` begin labels at their step (a free start pays its own waypoint).  A candidate whose value
    plus ``suf[k, v, h]`` (a bound on any completion from its state) is at most ``lb`` is not kept.  A label's
    predecessor is ``lab_idx = (v * Hs + h) * L + l`` of the state at the step before (-1 at a root)."""
    L = lab_val.shape[3]
    Hs = lab_val.shape[2]
    nw = lab_mem.shape[4]
    lab_cnt[:, :, :] = 0
    for k in range(0, k_mid + 1):
        # the roots that begin at step k
        for i in range(rk.shape[0]):
            if rk[i] != k:
                continue
            v, hs = rv[i], rh[i]
            g = 0.0
            for word in range(nw):
                mem[word] = 0
            if k >= 1:
                if alive_pen[k - 1, v, hs] != 0.0:
                    continue
                pos = (k - 1) * n + v
                g = r[pos]
                for q in range(cptr[pos], cptr[pos + 1]):
                    g += cw[cbit[q]]
                for word in range(nw):
                    mem[word] = cmask[pos, word] & relf[pos, word]
            if g + suf[k, v, hs] <= lb:
                stats[3] += 1
                continue
            lab_cnt[k, v, hs] = _insert(g, mem, -1, -1, lab_val[k, v, hs], lab_mem[k, v, hs], lab_slot[k, v, hs],
                                        lab_idx[k, v, hs], lab_cnt[k, v, hs], cw, table, stats)
        if k == k_mid:
            break
        # every label at step k extended by every move the turn rule allows
        for v in range(n):
            here = (k - 1) * n + v
            for hs in range(Hs):
                c = lab_cnt[k, v, hs]
                if c == 0:
                    continue
                for slot in range(H):
                    if fixed and not allowed[hs, slot]:
                        continue
                    j = nbr[v, slot]
                    if j < 0:
                        continue
                    hs2 = slot if fixed else 0
                    if alive_pen[k, j, hs2] != 0.0:
                        continue
                    pos = k * n + j                        # step k + 1 at node j
                    base = r[pos]
                    if k >= 1:
                        base -= ov[(here * H) + slot]
                    floor = lb - suf[k + 1, j, hs2]
                    for l in range(c):
                        g = base + lab_val[k, v, hs, l]
                        for q in range(cptr[pos], cptr[pos + 1]):
                            b = cbit[q]
                            w6, bit = b >> 6, np.uint64(1) << np.uint64(b & 63)
                            if lab_mem[k, v, hs, l, w6] & bit == 0 and (k == 0 or cmask[here, w6] & bit == 0):
                                g += cw[b]                 # a run's first step, not remembered from an earlier run
                        if g <= floor:
                            stats[3] += 1
                            continue
                        for word in range(nw):
                            paid = cmask[pos, word] if k == 0 else cmask[pos, word] & ~cmask[here, word]
                            mem[word] = (lab_mem[k, v, hs, l, word] | paid) & relf[pos, word]
                        cnt = _insert(g, mem, slot, (v * Hs + hs) * L + l, lab_val[k + 1, j, hs2],
                                      lab_mem[k + 1, j, hs2], lab_slot[k + 1, j, hs2], lab_idx[k + 1, j, hs2],
                                      lab_cnt[k + 1, j, hs2], cw, table, stats)
                        lab_cnt[k + 1, j, hs2] = cnt
                        if cnt > stats[2]:
                            stats[2] = cnt
    return L


def join(n, Hs, k, cw, table, f_val, f_mem, f_cnt, b_val, b_mem, b_cnt, out_val, out_f, out_b):
    """Per state ``(v, h)`` at step ``k``: the best ``value(f) + value(b) - x(M_f & M_b)`` over its forward labels
    ``f`` and backward labels ``b`` (``-inf`` where a side has none), and the two labels."""
    for v in range(n):
        for hs in range(Hs):
            best, bf, bb = -np.inf, -1, -1
            for a in range(f_cnt[v, hs]):
                fa = f_val[v, hs, a]
                for c in range(b_cnt[v, hs]):
                    g = fa + b_val[v, hs, c]
                    if g <= best:
                        continue
                    g -= _wsum(f_mem[v, hs, a], b_mem[v, hs, c], cw, table, 1)
                    if g > best:
                        best, bf, bb = g, a, c
            out_val[v, hs] = best
            out_f[v, hs] = bf
            out_b[v, hs] = bb


def kernels():
    """``(forward_dp, join)``, by the one loader (:mod:`.jit`; plain Python without numba)."""
    elementary.kernels()                       # the label rules compiled in their own module first
    ns = globals()
    ns["_wsum"], ns["_insert"] = elementary._wsum, elementary._insert
    table = load(__name__, ns, ("forward_dp", "join"))
    return table["forward_dp"], table["join"]


# -- the driver ------------------------------------------------------------------------------------------------

@dataclass
class BidirectionalResult:
    """What :meth:`BidirectionalBound.dssr` found."""
    bound: float                       # a bound on the optimum over the roots (at least lb when lb was given)
    k_mid: int
    memory: np.ndarray                 # element ids of C
    walk: list | None                  # the maximiser of the last DP
    walk_value: float                  # its exact coverage
    best_walk: list | None             # the best maximiser of any iteration (a real walk: an incumbent)
    best_walk_value: float             # its exact coverage
    iterations: int
    labels: tuple                      # labels created (forward, backward) in the last DP
    merges: tuple                      # labels merged because a state was full (forward, backward), last DP
    pruned: tuple                      # labels not kept against lb (forward, backward), last DP
    seconds: float
    history: list = field(default_factory=list)   # (|C|, bound, seconds, merges f/b, labels f/b) per iteration


class BidirectionalBound:
    """Forward and backward element-memory labels joined at ``k_mid`` (default: the middle of the horizon)."""

    def __init__(self, bm, problem, labels: int, words: int, k_mid: int | None = None, full: bool = False) -> None:
        K, n, Hs = bm.K, bm.n, bm.Hs
        self.bm, self.problem = bm, problem
        self.k_mid = int(K // 2 if k_mid is None else k_mid)
        if not 1 <= self.k_mid <= K - 1:
            raise ValueError(f"k_mid must be in 1..{K - 1}, not {self.k_mid}")
        self.L, self.nw = int(labels), int(words)
        # full: forward labels over the whole horizon too, for the joins at every step (:meth:`through_all`)
        self.full = bool(full)
        top = K if self.full else self.k_mid
        need = (top + 1) * n * Hs * self.L * (8 * self.nw + 24)
        if need > LABEL_BYTES:
            raise MemoryError(f"the forward labels would need {need / 2**30:.1f} GiB")
        self.back = ElementaryBound(bm, labels=labels, words=words, problem=problem)
        shape = (top + 1, n, Hs, self.L)
        self.f_val = np.zeros(shape)
        self.f_mem = np.zeros(shape + (self.nw,), dtype=np.uint64)
        self.f_cnt = np.zeros(shape[:3], dtype=np.int64)
        self.f_slot = np.zeros(shape, dtype=np.int64)
        self.f_idx = np.zeros(shape, dtype=np.int64)
        self._mem = np.zeros(self.nw, dtype=np.uint64)
        self.stats = np.zeros(4, dtype=np.int64)
        self.starts = root_states(problem, bm)

    @property
    def capacity(self) -> int:
        """The most memory elements a label can hold (64 per word)."""
        return 64 * self.nw

    def _relf(self, cmask):
        """``relf[(k-1) n + v]``: the memory elements some walk from ``v`` at step ``k`` sees at a later step."""
        bm = self.bm
        cm = cmask.reshape(bm.K, bm.n, self.nw)
        out = np.zeros_like(cm)
        nbr, valid = bm.nbr, bm.nbr >= 0
        for k in range(bm.K - 2, -1, -1):            # out[k] is step k + 1; its moves reach step k + 2 (index k + 1)
            nxt = cm[k + 1] | out[k + 1]
            acc = out[k]
            for slot in range(nbr.shape[1]):
                ok = valid[:, slot]
                acc[ok] |= nxt[nbr[ok, slot]]
        return out.reshape(bm.K * bm.n, self.nw)

    def _completion(self, seed):
        """``suf[k, v, h]`` for ``k <= k_mid``: the pairwise DP from the state to ``k_mid`` in the labels' currency (the
        rewards and overlaps of the backward DP's prefix bound: memory elements at their price, paid per run, a
        bound), seeded at ``k_mid`` by ``seed`` (the best backward label of each middle state)."""
        bm = self.bm
        r, ov = self.back.prefix_ops
        suf = np.full((self.k_mid + 1, bm.n, bm.Hs), NEG)
        suf[self.k_mid] = seed
        for k in range(self.k_mid - 1, -1, -1):
            step_ov = None if (ov is None or k == 0) else ov[k - 1]
            suf[k] = bm._step(r[k], step_ov, suf[k + 1], bm.alive_pen[k - 1] if k >= 1 else None)
        suf[~np.isfinite(suf)] = NEG
        return suf

    def _forward_labels(self, top, starts, suf, lb_labels) -> None:
        """The forward DP to step ``top`` from the roots ``starts``, on the backward DP's operators and memory."""
        bm, back, a = self.bm, self.back, self.back.a
        fdp, _ = kernels()
        self.stats[:] = 0
        fdp(bm.K, bm.n, bm.H, bm.fixed, a["nbr"], a["allowed"], a["alive_pen"], back.r, back.ov, back.cptr, back.cbit,
            back.cw, back.cmask, self._relf(back.cmask), top, _DEBRUIJN_TABLE, *starts, suf, lb_labels,
            self.f_val, self.f_mem, self.f_cnt, self.f_slot, self.f_idx, self._mem, self.stats)
        self.fstats, self.bstats = self.stats.copy(), back.stats.copy()

    def _join_at(self, k):
        """``(value, forward label, backward label)`` of the best join of every state at step ``k`` (without the
        constant)."""
        bm, back = self.bm, self.back
        _, jn = kernels()
        jv = np.empty((bm.n, bm.Hs))
        jf = np.empty((bm.n, bm.Hs), dtype=np.int64)
        jb = np.empty((bm.n, bm.Hs), dtype=np.int64)
        jn(bm.n, bm.Hs, k, back.cw, _DEBRUIJN_TABLE, self.f_val[k], self.f_mem[k], self.f_cnt[k],
           back.lab_val[k], back.lab_mem[k], back.lab_cnt[k], jv, jf, jb)
        return jv, jf, jb

    def evaluate(self, u, x, memory, lb=None) -> tuple[float, tuple]:
        """One bidirectional DP; returns the bound (without ``lb``) and its argmax: ``("join", v, h, f, b)`` or
        ``("back", root index, label)``, or ``None`` when every label was pruned."""
        bm, back, km = self.bm, self.back, self.k_mid
        rk, rv, rh = self.starts
        late = rk > km
        const = back.evaluate(u, x, memory, km, lb=lb)
        lb_labels = NEG if lb is None else float(lb) - const
        # the forward side's completion bound: seeded by the best backward label of every middle state
        suf = (self._completion(best_labels(back.lab_val[km], back.lab_cnt[km])) if lb is not None
               else np.zeros((km + 1, bm.n, bm.Hs)))
        early = ~late
        self._forward_labels(km, (rk[early], rv[early], rh[early]), suf, lb_labels)
        jv, jf, jb = self._join = self._join_at(km)
        self.join_values = jv + const
        self.const, self.suf, self.lb = const, suf, (NEG if lb is None else float(lb))
        best, arg = NEG, None
        if jv.size and np.isfinite(jv).any():
            i = int(np.argmax(jv))
            v, h = divmod(i, bm.Hs)
            best, arg = float(jv[v, h]) + const, ("join", v, h, int(jf[v, h]), int(jb[v, h]))
        if late.any():
            vals, labels = back.roots(rk[late], rv[late], rh[late])
            i = int(np.argmax(vals))
            if vals[i] > best:
                idx = np.flatnonzero(late)[i]
                best, arg = float(vals[i]), ("back", int(idx), int(labels[i]))
        return best, arg

    def through_all(self, u, x, memory, lb: float) -> np.ndarray:
        """``T[k-1, v, h]`` for every step: the join at every step of a backward DP over the whole horizon and a
        forward one over the whole horizon (``full=True``), for the memory set ``memory``.  A bound on every walk
        through the state worth more than ``lb`` (``-inf`` where there is none): every walk through ``(k, s)`` is a
        prefix to ``(k, s)`` and a suffix from it.  Forward labels are pruned by the best backward label of their
        state, an exact completion bound."""
        if not self.full:
            raise ValueError("through_all needs a BidirectionalBound(full=True)")
        bm, back, K = self.bm, self.back, self.bm.K
        rk = self.starts[0]
        const = back.evaluate(u, x, memory, int(rk.min()) if rk.size else 0, lb=lb)
        # (K + 1, n, Hs): the best suffix label of every state, the forward labels' completion bound
        self._forward_labels(K, self.starts, best_labels(back.lab_val, back.lab_cnt), float(lb) - const)
        T = np.full((K, bm.n, bm.Hs), NEG)
        for k in range(1, K + 1):
            T[k - 1] = self._join_at(k)[0] + const
        T[~np.isfinite(T)] = NEG
        return T

    def through_values(self) -> np.ndarray:
        """``T[k-1, v, h]``, after :meth:`evaluate` with ``lb``: a bound on the coverage of every walk in state
        ``(v, h)`` at step ``k`` that is worth more than ``lb``, ``-inf`` where there is none.

        * ``k < k_mid``: the best forward label there plus its completion bound (the pairwise DP to ``k_mid``
          seeded by the best backward labels), the constant included;
        * ``k = k_mid``: the join;
        * ``k > k_mid``: the best prefix into the state (the pairwise DP forward from ``k_mid`` seeded by the best
          forward labels, and from the free starts after ``k_mid``) plus its best backward label.

        A dominated or merged label is below one that is kept, and a pruned one belongs to walks worth at most
        ``lb``, as in :meth:`~.elementary.ElementaryBound.through_values`."""
        if self.lb == NEG:
            raise ValueError("through_values needs a DP run with lb (the completion bounds)")
        bm, back, km, K = self.bm, self.back, self.k_mid, self.bm.K
        T = np.full((K, bm.n, bm.Hs), NEG)
        fbest = best_labels(self.f_val, self.f_cnt)
        T[:km - 1] = fbest[1:km] + self.suf[1:km] + self.const
        T[km - 1] = self.join_values
        if km < K:
            r, ov = back.prefix_ops
            F = prefix_bounds(self.problem, bm, r, ov, back._arcs, seed=(km, fbest[km].reshape(-1)))
            bbest = best_labels(back.lab_val[km + 1:], back.lab_cnt[km + 1:])
            T[km:] = F[km:].reshape(K - km, bm.n, bm.Hs) + bbest + self.const
        T[~np.isfinite(T)] = NEG
        return T

    def join_walks(self, m: int) -> list[list[tuple[int, int]]]:
        """The walks behind the best joins of the ``m`` middle states with the largest joins, after
        :meth:`evaluate`: real walks, each a candidate incumbent (the labels pay nearly each element once, so the
        best joins are nearly the best walks)."""
        jv, jf, jb = self._join
        flat = jv.ravel()
        order = np.argsort(-flat, kind="stable")[:m]
        walks = []
        for i in order:
            if not np.isfinite(flat[i]):
                break
            v, h = divmod(int(i), self.bm.Hs)
            walks.append(self.walk_of(("join", v, h, int(jf[v, h]), int(jb[v, h]))))
        return walks

    def forward_walk(self, v: int, h: int, label: int) -> list[tuple[int, int]]:
        """The prefix behind a forward label at ``k_mid``: its ``(step, node)`` waypoints from its root."""
        Hs, L = self.bm.Hs, self.L
        k, path = self.k_mid, []
        while True:
            if k >= 1:
                path.append((k, v))
            idx = int(self.f_idx[k, v, h, label])
            if idx < 0:
                break
            s, label = divmod(idx, L)
            v, h = divmod(s, Hs)
            k -= 1
        return path[::-1]

    def walk_of(self, arg) -> list[tuple[int, int]] | None:
        if arg is None:
            return None
        if arg[0] == "join":
            _, v, h, f, b = arg
            tail = self.back.walk(self.k_mid, v, h, b)
            return self.forward_walk(v, h, f) + tail[1:]
        _, i, label = arg
        if label < 0:
            return None
        rk, rv, rh = self.starts
        return self.back.walk(int(rk[i]), int(rv[i]), int(rh[i]), label)

    def dssr(self, u, x, iterations: int = DSSR_ITERATIONS, grow: int = GROW, lb: float | None = None,
             time_limit: float | None = None, full_price: bool = True,
             through: np.ndarray | None = None, rel_slack: float = 2e-9,
             candidates: bool = True, memory=None) -> BidirectionalResult:
        """Grow the memory from ``memory`` (default: empty) by the elements the joined maximiser is credited beyond their value (see
        :meth:`~.elementary.ElementaryBound.dssr`); the least bound over the iterations, at least ``lb``.  A
        maximiser worth more than ``lb`` (a real walk) becomes the ``lb`` of the iterations after it, less
        ``rel_slack`` of the mass (so that its own labels, and the states it passes, stay); with ``candidates``
        the walks of the best joins at :data:`JOIN_WALKS` middle states are evaluated as well.
        ``through`` (``(K, n, Hs)``, with ``lb``): lowered in place after every DP to :meth:`through_values`."""
        bm = self.bm
        t0 = time.perf_counter()
        capacity = self.capacity
        memory = np.zeros(0, dtype=np.int64) if memory is None else np.unique(np.asarray(memory, dtype=np.int64))
        if memory.size > capacity:
            raise ValueError(f"memory set of {memory.size} elements > capacity {capacity}")
        history, walk, walk_value, it, best = [], None, NEG, 0, np.inf
        best_walk, best_walk_value = None, NEG
        slack = rel_slack * max(float(np.sum(u)), 1e-300)
        floor = NEG if lb is None else float(lb)
        for it in range(1, max(iterations, 1) + 1):  # noqa: B007 (reported)
            xe = np.array(x, dtype=np.float64)
            if full_price and memory.size:
                xe[memory] = u[memory]
            b, arg = self.evaluate(u, xe, memory, lb=lb)
            if through is not None:
                np.minimum(through, self.through_values(), out=through)
            b = max(b, floor)
            best = min(best, b)
            history.append((int(memory.size), b, time.perf_counter() - t0, int(self.fstats[1]), int(self.bstats[1]),
                            int(self.fstats[0]), int(self.bstats[0])))
            walk = self.walk_of(arg)
            if walk is None:
                walk_value = NEG
                break                                  # every label pruned: lb is the optimum's bound
            walk_value = coverage(bm, u, walk)
            # the maximiser and the walks of the best joins at other middle states: candidate incumbents
            for cand in [walk] + (self.join_walks(JOIN_WALKS) if candidates else []):
                value = coverage(bm, u, cand)
                if value > best_walk_value:
                    best_walk, best_walk_value = cand, value
            if lb is not None and best_walk_value - slack > lb:
                lb = floor = best_walk_value - slack       # a real walk: prune against it from now on
            if best <= floor or (time_limit is not None and time.perf_counter() - t0 > time_limit):
                break
            grown = grown_memory(bm, walk, u, x, memory, grow, capacity)
            if grown is None:
                break
            memory = grown
        f, bk = self.fstats, self.bstats
        return BidirectionalResult(bound=best, k_mid=self.k_mid, memory=memory, walk=walk, walk_value=walk_value,
                                   best_walk=best_walk, best_walk_value=best_walk_value,
                                   iterations=it, labels=(int(f[0]), int(bk[0])), merges=(int(f[1]), int(bk[1])),
                                   pruned=(int(f[3]), int(bk[3])), seconds=time.perf_counter() - t0,
                                   history=history)


__all__ = ["BidirectionalBound", "BidirectionalResult"]
