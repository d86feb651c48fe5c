"""The element-memory DP: a longest-path bound that pays each remembered element once.

The pairwise DP of :class:`~uavsearch.native.bounds.StateBound` pays an element once per *run* of sightings
(a run: consecutive steps that see it), so a walk that comes back to mass it saw long ago is paid for it
again.  This DP splits the elements into a *memory set* ``C`` (at most ``64 * words`` elements) and the rest,
and pays the elements of ``C`` at most once along a walk.

With prices ``0 <= x <= u`` (``u``: the uncovered weights), a label at state ``(k, v, h)`` stands for a suffix of a
walk (steps ``k+1 .. K``) and carries::

    value(label)  = sum_{e not in C} x_e runs_e  +  sum_{e in C} x_e [a run of e starts and e is not remembered]
    memory(label) = the elements of C the suffix has paid                                    (a bitset)

Extending a label at ``(k+1, v', h')`` backward by the move ``(k, v) -> (k+1, v')`` adds::

    r_x(k+1, v') - ov_x(k, v -> v')  +  sum_{e in C, seen(k+1, v'), not seen(k, v), not remembered} x_e ,
    memory |= those elements

with ``r_x, ov_x`` the rewards and overlaps of the prices outside ``C``.  **Bound**: for every walk ``W``::

    cov_u(W) <= sum_e (u_e - x_e)  +  value(W)

since every element the walk sees is paid at least once (the first step of its last run is paid, and an element is
remembered only where it was paid).  ``x = u`` on ``C`` (``full_price``) drops their share of the constant.
``C`` empty is the priced pairwise DP; ``C`` = every element with unbounded labels is the optimum itself.

**Dominance.**  At one state, label ``a`` dominates ``b`` when ``value_a - x(M_a minus M_b) >= value_b``: any
prefix earns on ``a`` at most ``x(M_a minus M_b)`` less than on ``b`` (the common case ``M_a ⊆ M_b``,
``value_a >= value_b`` is the ng-route rule).  Memory bits that no walk prefix into the state can see again
are cleared first (exact).

**Capacity.**  At most ``labels`` labels per state.  A label that finds its state full is merged with the
label that shares most remembered mass: ``(max of the values, intersection of the memories)`` dominates
both, so a full state loosens the bound and never invalidates it.

**Pruning by a known walk** (``lb``).  A label whose value plus a bound on every prefix into its state
(:func:`~uavsearch.native.bounds.prefix_bounds` with the same prices) is at most ``lb`` is dropped; the bound
is then ``max(DP, lb)``, which is all a search that holds a walk worth ``lb`` needs.

**DSSR** (decremental state-space relaxation, Righini and Salani 2008; Boland, Dethridge and Dumitrescu
2006): ``C`` starts empty and grows by the elements on which the DP's maximiser is credited beyond their value
(seen in two runs, or unseen and paid in the constant), the heaviest first; every iteration's bound is valid,
and each root keeps the least.

The kernel is one Python function compiled by numba (:func:`kernels`); without numba the same function runs
as plain Python (slow, for tests on tiny instances).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..problem.kinematics import NO_HEADING
from .bounds import prefix_bounds, state_arcs
from .jit import load

NEG = -np.inf

#: Labels kept per state, and 64-bit words of memory (``64 * words`` elements at most in ``C``).
LABELS = 16
WORDS = 2
#: Elements added to ``C`` per DSSR iteration, and iterations at most.
GROW = 8
DSSR_ITERATIONS = 24
#: Label storage is refused above this many bytes (the DP is a bound: the caller falls back to the pairwise one).
LABEL_BYTES = 1 << 30

_DEBRUIJN = 0x03F79D71B4CB0A89
_DEBRUIJN_TABLE = np.zeros(64, dtype=np.int64)
for _i in range(64):
    _DEBRUIJN_TABLE[(((1 << _i) * _DEBRUIJN) & 0xFFFFFFFFFFFFFFFF) >> 58] = _i


# -- the kernel (compiled by numba on first use) ------------------------------------------------------------

def _wsum(a, b, cw, table, mode):
    """Weighted popcount: ``mode = 0``: the mass of ``a & ~b``; ``1``: of ``a & b`` (rows of uint64 words)."""
    s = 0.0
    for word in range(a.shape[0]):
        x = a[word] & ~b[word] if mode == 0 else a[word] & b[word]
        while x != 0:
            low = x & (~x + np.uint64(1))
            s += cw[word * 64 + table[(low * np.uint64(_DEBRUIJN)) >> np.uint64(58)]]
            x = x ^ low
    return s


def _insert(val, mem, slot, idx, lab_val, lab_mem, lab_slot, lab_idx, cnt, cw, table, stats):
    """Insert a candidate label into one state's labels (``cnt`` of them); returns the new count."""
    L = lab_val.shape[0]
    for s in range(cnt):
        if lab_val[s] >= val and lab_val[s] - _wsum(lab_mem[s], mem, cw, table, 0) >= val:
            return cnt                                    # dominated
    s = 0
    while s < cnt:
        if val >= lab_val[s] and val - _wsum(mem, lab_mem[s], cw, table, 0) >= lab_val[s]:
            cnt -= 1                                      # dominated by the candidate: the last label moves here
            lab_val[s] = lab_val[cnt]
            lab_mem[s, :] = lab_mem[cnt, :]
            lab_slot[s] = lab_slot[cnt]
            lab_idx[s] = lab_idx[cnt]
        else:
            s += 1
    if cnt < L:
        lab_val[cnt] = val
        lab_mem[cnt, :] = mem
        lab_slot[cnt] = slot
        lab_idx[cnt] = idx
        stats[0] += 1
        return cnt + 1
    # full: merge with the label sharing most remembered mass (max value, intersection of memories)
    best, best_s = -1.0, 0
    for s in range(cnt):
        shared = _wsum(lab_mem[s], mem, cw, table, 1)
        if shared > best:
            best, best_s = shared, s
    for word in range(mem.shape[0]):
        lab_mem[best_s, word] = lab_mem[best_s, word] & mem[word]
    if val > lab_val[best_s]:
        lab_val[best_s] = val
        lab_slot[best_s] = slot
        lab_idx[best_s] = idx
    stats[1] += 1
    return cnt


def memory_dp(K, n, H, fixed, nbr, turn_next, alive_pen, r, ov, cptr, cbit, cw, cmask, rel, k_lo, table,
              pre, lb, lab_val, lab_mem, lab_cnt, lab_slot, lab_idx, cand_val, cand_mem, cand_n, stats):
    """The backward label DP, steps ``K .. k_lo``: labels of every state into ``lab_*`` (see the module).  A
    label whose value plus ``pre[k, v, h]`` (a bound on any prefix ending in its state) is at most ``lb`` is not
    kept (``stats[3]`` counts them): the walks it stands for are worth at most ``lb``."""
    L = lab_val.shape[3]
    Hs = lab_val.shape[2]
    nw = lab_mem.shape[4]
    lab_cnt[:, :, :] = 0
    for v in range(n):
        for hs in range(Hs):
            if alive_pen[K - 1, v, hs] == 0.0:
                lab_val[K, v, hs, 0] = 0.0
                lab_mem[K, v, hs, 0, :] = 0
                lab_slot[K, v, hs, 0] = -1
                lab_idx[K, v, hs, 0] = -1
                lab_cnt[K, v, hs] = 1
    nt = turn_next.shape[1]
    for k in range(K - 1, k_lo - 1, -1):
        for v in range(n):
            # the candidates through each move out of v, once (every heading-in that allows the move shares them)
            for slot in range(H):
                cand_n[slot] = 0
                j = nbr[v, slot]
                if j < 0:
                    continue
                hs2 = slot if fixed else 0
                c = lab_cnt[k + 1, j, hs2]
                if c == 0:
                    continue
                pos = k * n + j                           # step k + 1 at node j
                base = r[pos]
                if k >= 1:
                    base -= ov[((k - 1) * n + v) * H + slot]
                here = (k - 1) * n + v                    # step k at node v (k >= 1)
                for l in range(c):
                    g = base + lab_val[k + 1, j, hs2, l]
                    for q in range(cptr[pos], cptr[pos + 1]):
                        b = cbit[q]
                        w6, bit = b >> 6, np.uint64(1) << np.uint64(b & 63)
                        if lab_mem[k + 1, j, hs2, l, w6] & bit == 0 and (k == 0 or cmask[here, w6] & bit == 0):
                            g += cw[b]                    # a run's first step, not remembered from a later run
                    cand_val[slot, l] = g
                    for word in range(nw):
                        if k == 0:
                            cand_mem[slot, l, word] = 0
                            continue
                        # remembered: what this step paid (a run's first step); forgotten: what no walk before
                        # step k + 1 can see again (rel), exactly
                        paid = cmask[pos, word] & ~cmask[here, word]
                        cand_mem[slot, l, word] = (lab_mem[k + 1, j, hs2, l, word] | paid) & rel[here, word]
                cand_n[slot] = c
            for hs in range(Hs):
                if k >= 1 and alive_pen[k - 1, v, hs] != 0.0:
                    continue
                cnt = 0
                floor = lb - pre[k, v, hs]                  # a label at most this cannot beat lb
                # the moves this heading-in allows: the turn rule's slots (fixed wing, a heading), else every slot
                turned = fixed and hs < 6
                for ti in range(nt if turned else H):
                    slot = turn_next[hs, ti] if turned else ti
                    for l in range(cand_n[slot]):
                        if cand_val[slot, l] <= floor:
                            stats[3] += 1
                            continue
                        cnt = _insert(cand_val[slot, l], cand_mem[slot, l], slot, l, lab_val[k, v, hs],
                                      lab_mem[k, v, hs], lab_slot[k, v, hs], lab_idx[k, v, hs], cnt, cw, table, stats)
                lab_cnt[k, v, hs] = cnt
                if cnt > stats[2]:
                    stats[2] = cnt
    return L


def root_labels(n, rk, rv, rh, r, cptr, cbit, cw, lab_val, lab_mem, lab_cnt, out_val, out_idx):
    """The bound of each root state ``(rk, rv, rh)`` (without the constant): its best label plus, at a free
    start (``rk >= 1``), what its own first waypoint earns; ``-inf`` where no label is."""
    for i in range(rk.shape[0]):
        k, v, hs = rk[i], rv[i], rh[i]
        best, arg = -np.inf, -1
        pos = (k - 1) * n + v
        for l in range(lab_cnt[k, v, hs]):
            g = lab_val[k, v, hs, l]
            if k >= 1:
                g += r[pos]
                for q in range(cptr[pos], cptr[pos + 1]):
                    b = cbit[q]
                    if (lab_mem[k, v, hs, l, b >> 6] >> np.uint64(b & 63)) & np.uint64(1) == 0:
                        g += cw[b]
            if g > best:
                best, arg = g, l
        out_val[i] = best
        out_idx[i] = arg


def kernels():
    """``(memory_dp, root_labels)``, by the one loader (:mod:`.jit`; plain Python without numba)."""
    table = load(__name__, globals(), ("memory_dp", "root_labels"), ("_wsum", "_insert"))
    return table["memory_dp"], table["root_labels"]


# -- the driver ------------------------------------------------------------------------------------------------

@dataclass
class ElementaryResult:
    """What :meth:`ElementaryBound.dssr` found: the bound of every root, the memory set and the trace."""
    bound: float                       # const + max over roots: a bound on the optimum over these roots
    root_values: np.ndarray            # per root (same order as the roots asked for), constant included
    memory: np.ndarray                 # element ids of C
    walk: list | None                  # the maximiser of the last DP (its (step, node) waypoints)
    walk_value: float                  # its exact coverage of u
    iterations: int
    labels: int                        # labels created in the last DP
    merges: int                        # labels merged because a state was full, in the last DP
    pruned: int                        # labels not kept because they cannot beat lb, in the last DP
    max_labels: int                    # the most labels any state held, in the last DP
    seconds: float
    history: list = field(default_factory=list)   # (|C|, bound, seconds) per iteration


class ElementaryBound:
    """The element-memory DP on a :class:`~uavsearch.native.bounds.StateBound`'s operators.

    ``evaluate(u, x, memory)`` runs one DP; :meth:`dssr` grows the memory set; :meth:`state_values` gives the
    per-state suffix bound ``V[k, v, h]`` (the best label), which a search may use as a cap at any node."""

    def __init__(self, bm, labels: int = LABELS, words: int = WORDS, problem=None, ng: int | None = None) -> None:
        if labels < 1 or words < 1:
            raise ValueError("labels and words must be >= 1")
        if ng is not None and ng < 0:
            raise ValueError("ng must be None or >= 0")
        self.bm, self.L, self.nw = bm, int(labels), int(words)
        self.ng = None if ng is None else int(ng)
        K, n, Hs = bm.K, bm.n, bm.Hs
        need = (K + 1) * n * Hs * self.L * (8 * self.nw + 24)
        if need > LABEL_BYTES:
            raise MemoryError(f"the element-memory DP would need {need / 2**30:.1f} GiB of labels")
        self.a = bm.kernel_arrays()
        self.lab_val = np.zeros((K + 1, n, Hs, self.L))
        self.lab_mem = np.zeros((K + 1, n, Hs, self.L, self.nw), dtype=np.uint64)
        self.lab_cnt = np.zeros((K + 1, n, Hs), dtype=np.int64)
        self.lab_slot = np.zeros((K + 1, n, Hs, self.L), dtype=np.int64)
        self.lab_idx = np.zeros((K + 1, n, Hs, self.L), dtype=np.int64)
        self.cand_val = np.zeros((bm.H, self.L))
        self.cand_mem = np.zeros((bm.H, self.L, self.nw), dtype=np.uint64)
        self.cand_n = np.zeros(bm.H, dtype=np.int64)
        self.stats = np.zeros(4, dtype=np.int64)
        # seen(k, v) of every position (k - 1) n + v, as CSR over elements
        self.seen_ptr, self.seen_idx = self.a["seen_ptr"], self.a["seen_idx"]
        self.memory = np.zeros(0, dtype=np.int64)
        self.const = 0.0
        self.lb = NEG
        # the problem (start states, latest start) for the prefix bounds of pruning by a lower bound
        self.problem = problem
        self._arcs = state_arcs(bm) if problem is not None else None
        self._zeros_pre = np.zeros((K + 1, n, Hs))
        self.r = np.zeros(K * n)

    @property
    def capacity(self) -> int:
        return 64 * self.nw

    def _memory_arrays(self, memory, price):
        bm = self.bm
        bit = np.full(bm.E, -1, dtype=np.int64)
        bit[memory] = np.arange(memory.size)
        b = bit[self.seen_idx]
        keep = b >= 0
        pos = np.repeat(np.arange(bm.K * bm.n), np.diff(self.seen_ptr))
        cptr = np.zeros(bm.K * bm.n + 1, dtype=np.int64)
        np.add.at(cptr, pos[keep] + 1, 1)
        cptr = np.cumsum(cptr)
        cbit = b[keep]                                    # in position order (seen_idx is grouped by position)
        cmask = np.zeros((bm.K * bm.n, self.nw), dtype=np.uint64)
        if cbit.size:
            np.bitwise_or.at(cmask, (pos[keep], cbit >> 6), np.left_shift(np.uint64(1), (cbit & 63).astype(np.uint64)))
        cw = np.zeros(self.capacity)
        cw[:memory.size] = price[memory]
        # rel[(k-1) n + v]: the memory elements some walk prefix ending in v at step k sees (forward closure over
        # the moves): a label's memory outside it can never be seen again, so it is dropped without loss
        rel = cmask.reshape(bm.K, bm.n, self.nw).copy()
        nbr = bm.nbr
        valid = nbr >= 0
        for k in range(1, bm.K):
            prev = rel[k - 1]
            acc = rel[k]
            for slot in range(nbr.shape[1]):
                ok = valid[:, slot]
                acc[ok] |= prev[nbr[ok, slot]]
            if not bm.fixed:
                acc |= prev                                  # hover (already a slot for a rotary wing; harmless)
        if self.ng is not None:
            # ng-sets over elements near in space: at step k in v a label remembers only the memory elements that
            # some node within ``ng`` lattice moves of v sees at step k; the others are forgotten (paid again if a
            # prefix sees them again: a relaxation, so still a bound), which keeps far fewer distinct memories
            near = cmask.reshape(bm.K, bm.n, self.nw).copy()
            for _ in range(self.ng):
                grown = near.copy()
                for slot in range(6):                        # the six lattice neighbours (slot 6 is a hover)
                    ok = valid[:, slot]
                    grown[:, ok] |= near[:, nbr[ok, slot]]
                near = grown
            rel &= near
        return cptr, cbit, cw, cmask, rel.reshape(bm.K * bm.n, self.nw)

    def evaluate(self, u: np.ndarray, x: np.ndarray, memory: np.ndarray, k_lo: int, lb: float | None = None) -> float:
        """One DP for the uncovered weights ``u``, prices ``0 <= x <= u`` outside ``memory`` (element ids, at
        most :attr:`capacity`); returns the constant ``sum_{e not in C} (u_e - x_e)`` of the bound."""
        bm = self.bm
        memory = np.asarray(memory, dtype=np.int64)
        if memory.size > self.capacity:
            raise ValueError(f"memory set of {memory.size} elements > capacity {self.capacity}")
        xm = np.clip(np.asarray(x, dtype=np.float64), 0.0, u)
        self.const = float((u - xm).sum())
        xo = xm.copy()
        xo[memory] = 0.0                                     # the memory elements are paid by the labels
        self.r = bm.reward_op @ xo
        ov = bm.overlap_op @ xo if bm.pairwise else np.zeros(max(bm.K - 1, 1) * bm.n * bm.H)
        self.cptr, self.cbit, self.cw, cmask, rel = self._memory_arrays(memory, xm)
        self.memory, self.cmask, self.ov = memory, cmask, ov
        pre = self._zeros_pre
        self.lb = NEG if lb is None else float(lb)
        self.prefix_ops = None
        if lb is not None:
            # a bound on every prefix, in the same currency as the labels: the pairwise DP forward with the prices
            # outside the memory and the memory elements at their price (a remembered element is paid at most once
            # per run, so the pairwise count bounds it); the constant is part of the labels' threshold
            y = xo.copy()
            y[memory] = xm[memory]
            r2 = (bm.reward_op @ y).reshape(bm.K, bm.n)
            ov2 = (bm.overlap_op @ y).reshape(bm.K - 1, bm.n, bm.H) if bm.pairwise else None
            self.prefix_ops = (r2, ov2)           # these prices' rewards and overlaps (:mod:`.bidirectional`)
            F = prefix_bounds(self.problem, bm, r2, ov2, self._arcs)
            pre = np.zeros((bm.K + 1, bm.n, bm.Hs))
            pre[1:] = F.reshape(bm.K, bm.n, bm.Hs)
            pre[1:][~np.isfinite(pre[1:])] = NEG
            lb_labels = float(lb) - self.const
        else:
            lb_labels = NEG
        self.pre = pre
        dp, _ = kernels()
        a = self.a
        self.stats[:] = 0
        dp(bm.K, bm.n, bm.H, bm.fixed, a["nbr"], a["turn_next"], a["alive_pen"], self.r, ov, self.cptr, self.cbit,
           self.cw, cmask, rel, int(k_lo), _DEBRUIJN_TABLE, pre, lb_labels, self.lab_val, self.lab_mem, self.lab_cnt, self.lab_slot,
           self.lab_idx, self.cand_val, self.cand_mem, self.cand_n, self.stats)
        return self.const

    def roots(self, rk, rv, rh) -> tuple[np.ndarray, np.ndarray]:
        """``(bound, label)`` of each root state after :meth:`evaluate` (the constant included)."""
        _, roots = kernels()
        rk, rv, rh = (np.asarray(a, dtype=np.int64) for a in (rk, rv, rh))
        val, idx = np.empty(rk.size), np.empty(rk.size, dtype=np.int64)
        roots(self.bm.n, rk, rv, rh, self.r, self.cptr, self.cbit, self.cw, self.lab_val, self.lab_mem,
              self.lab_cnt, val, idx)
        return val + self.const, idx

    def state_values(self) -> np.ndarray:
        """``V[k, v, h]``: the best label of every state after :meth:`evaluate` (``-inf`` where none), the
        constant included: a bound on what steps ``k+1 .. K`` add from the state."""
        return best_labels(self.lab_val, self.lab_cnt) + self.const

    def through_values(self) -> np.ndarray:
        """``T[k-1, v, h]``, after :meth:`evaluate` with ``lb``: a bound on the coverage of every walk in state
        ``(v, h)`` at step ``k`` that is worth more than ``lb``, ``-inf`` where there is none.

        ``T = pre + V``: the prefix bound into the state (the pairwise DP forward in the labels' currency) plus
        its best label (:meth:`state_values`, the constant included).  A walk's coverage is at most the constant
        plus what its prefix earns plus what its suffix's label is worth (every element it sees is paid at least
        once, by the prefix or by the label); a dominated or merged label is below one that is kept, and a pruned
        one belongs to walks worth at most ``lb``."""
        if self.lb == NEG:
            raise ValueError("through_values needs a DP run with lb (the prefix bounds)")
        T = self.pre[1:] + self.state_values()[1:]
        T[~np.isfinite(T)] = NEG
        return T

    def walk(self, k: int, v: int, h: int, label: int) -> list[tuple[int, int]]:
        """The walk behind a label: ``(step, node)`` from ``(k, v)`` (a free start's own waypoint included) to K."""
        bm = self.bm
        hs = h if bm.fixed else 0
        path = [(k, v)] if k > 0 else []
        while k < bm.K:
            slot = int(self.lab_slot[k, v, hs, label])
            nxt = int(self.lab_idx[k, v, hs, label])
            v = int(bm.nbr[v, slot])
            hs = slot if bm.fixed else 0
            k, label = k + 1, nxt
            path.append((k, v))
        return path

    def dssr(self, u: np.ndarray, x: np.ndarray, starts, iterations: int = DSSR_ITERATIONS, grow: int = GROW,
             memory=None, time_limit: float | None = None, target: float | None = None,
             full_price: bool = False, lb: float | None = None, through: np.ndarray | None = None) -> ElementaryResult:
        """Grow the memory set from ``memory`` (default: empty) by the elements the maximiser counts more than
        once; ``starts = (rk, rv, rh)`` are the root states (free starts at ``rk >= 1``, or the step-0 start
        state).  Stops when the maximiser counts nothing twice, ``C`` is full, ``iterations`` DPs ran, the time
        is up, or the bound reaches ``target`` (nothing to prove above it).

        ``lb``: the value of a known walk (needs the ``problem`` at construction).  Labels that cannot beat it are
        pruned by their completion bound, so the DP keeps far fewer; the bound reported is then
        ``max(DP bound, lb)`` and each root's value at least ``lb``, which is all a search needs to prune.

        ``through`` (``(K, n, Hs)``, with ``lb``): lowered in place after every DP to :meth:`through_values`, the
        bound on every walk through each state that is worth more than ``lb`` (state fixing)."""
        bm = self.bm
        t0 = time.perf_counter()
        rk, rv, rh = (np.asarray(a, dtype=np.int64) for a in starts)
        k_lo = int(rk.min()) if rk.size else 0
        memory = np.zeros(0, dtype=np.int64) if memory is None else np.asarray(memory, dtype=np.int64)
        history, walk, walk_value, it = [], None, NEG, 0
        best_vals, best = None, np.inf
        for it in range(1, max(iterations, 1) + 1):  # noqa: B007 (reported)
            xe = x
            if full_price and memory.size:
                xe = np.array(x, dtype=np.float64)
                xe[memory] = u[memory]                       # remembered elements at their whole weight
            self.evaluate(u, xe, memory, k_lo, lb=lb if self.problem is not None else None)
            if through is not None:
                np.minimum(through, self.through_values(), out=through)
            vals, labels = self.roots(rk, rv, rh)
            if self.lb > NEG:
                vals = np.maximum(vals, self.lb)             # pruned roots: worth at most lb
            i = int(np.argmax(vals)) if vals.size else -1
            b = float(vals[i]) if i >= 0 else NEG
            if best_vals is None:
                best_vals = vals
            else:
                best_vals = np.minimum(best_vals, vals)        # every memory set gives a bound: keep the least
            best = min(best, float(best_vals.max(initial=NEG)))
            history.append((int(memory.size), b, time.perf_counter() - t0))
            if i < 0 or not np.isfinite(b):
                break
            if labels[i] < 0:
                walk, walk_value = None, NEG
                break                                          # every label pruned: lb is proved the optimum
            walk = self.walk(int(rk[i]), int(rv[i]), int(rh[i]), int(labels[i]))
            walk_value = coverage(bm, u, walk)
            if target is not None and best <= target:
                break
            if time_limit is not None and time.perf_counter() - t0 > time_limit:
                break
            grown = grown_memory(bm, walk, u, x, memory, grow, self.capacity)
            if grown is None:
                break                                          # no room, or the maximiser counts nothing twice
            memory = grown
        return ElementaryResult(bound=best, root_values=best_vals if best_vals is not None else np.empty(0),
                                memory=memory, walk=walk, walk_value=walk_value, iterations=it,
                                labels=int(self.stats[0]), merges=int(self.stats[1]), pruned=int(self.stats[3]), max_labels=int(self.stats[2]),
                                seconds=time.perf_counter() - t0, history=history)


def best_labels(lab_val, lab_cnt) -> np.ndarray:
    """The best label value of every state (``-inf`` where it has none): ``lab_val[..., :lab_cnt]`` maximised over
    its last axis."""
    held = np.arange(lab_val.shape[-1]) < lab_cnt[..., None]
    return np.where(held, lab_val, NEG).max(axis=-1)


def coverage(bm, u, walk) -> float:
    """The mass ``u`` a walk (``(step, node)`` waypoints) covers, each element once."""
    return float(u[np.unique(np.concatenate([bm.seen(k, v) for k, v in walk]))].sum()) if walk else 0.0


def grown_memory(bm, walk, u, x, memory, grow: int, capacity: int):
    """DSSR's rule (one home for the backward DP and :mod:`.bidirectional`): ``memory`` and the at most ``grow``
    elements (room permitting) on which the maximiser ``walk`` is credited most beyond their exact value, where
    ``(u - x) + x runs`` stands against ``u [seen]``: ``x (runs - 1)`` when seen more than once, ``u - x`` when not
    seen at all (the constant's slack).  ``None`` when there is no room or nothing to add."""
    room = capacity - memory.size
    if room <= 0:
        return None
    runs = bm.runs(walk)
    xm = np.clip(x, 0.0, u)
    score = np.where(runs >= 2, xm * (runs - 1), np.where(runs == 0, u - xm, 0.0))
    score[memory] = 0.0
    cand = np.flatnonzero(score > 0)
    if cand.size == 0:
        return None
    cand = cand[np.argsort(-score[cand], kind="stable")][:min(grow, room)]
    return np.concatenate([memory, cand])


def root_states(problem, bm):
    """The root states ``(rk, rv, rh)`` of a problem: its step-0 start state, or every free start (step 1 to
    the latest start, alive, no heading yet)."""
    if problem.start_nodes is not None:
        h = problem.structure.start[1] if bm.fixed else 0
        return np.array([0]), np.array([problem.start_nodes[1]]), np.array([h])
    h = NO_HEADING if bm.fixed else 0
    rk, rv = [], []
    for k0 in range(1, problem.structure.latest_start + 1):
        vs = np.flatnonzero(bm.alive[k0 - 1, :, h])
        rk.extend([k0] * vs.size)
        rv.extend(vs.tolist())
    return np.array(rk, dtype=np.int64), np.array(rv, dtype=np.int64), np.full(len(rk), h, dtype=np.int64)


__all__ = ["DSSR_ITERATIONS", "ElementaryBound", "ElementaryResult", "GROW", "LABELS", "WORDS", "best_labels",
           "coverage", "grown_memory", "root_states"]
