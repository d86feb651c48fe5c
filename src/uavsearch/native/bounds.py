"""Longest-path upper bounds on the coverage still to be won (for branch and bound).

Given the elements not covered yet (weights ``u``), the best walk from a state
onwards is bounded by a longest path in the time-expanded state graph (a DAG)
whose arc into ``(k+1, v')`` earns the uncovered mass ``v'`` sees at step
``k+1``.  Summing these ignores double coverage, in the spirit of the MEAN and
DMEAN bounds the paper cites (Sect. 6).

``pairwise`` (the default) tightens it: the arc ``(k, v) -> (k+1, v')`` earns
only the mass seen at ``k+1`` that was *not* seen at ``k`` from ``v``.  Still an
upper bound, since the union of the covered sets is at most the sum of these
increments.  For the paper's geometry (l = 4, FOV radius 2.5, drift one cell per
step) a fixed wing cannot see a cell at both ``k`` and ``k + j`` for
``2 <= j <= 6``, so the bound is exact unless a walk loops back on itself.
"""

from __future__ import annotations

import copy
import time

import numpy as np
import scipy.sparse as sp

from ..defaults import HEADING_SLOTS
from ..problem.kinematics import NO_HEADING, latest_start, next_headings
from .jit import HAVE_NUMBA
from .kernels import compiled as kernel

NEG = -np.inf


class StateBound:
    """Precomputed operators; :meth:`value_to_go` runs the DP for a vector of uncovered weights."""

    def __init__(self, problem, pairwise: bool = True, compiled: bool | None = None) -> None:
        self.compiled = HAVE_NUMBA if compiled is None else (compiled and HAVE_NUMBA)
        self.K, self.n = problem.K, problem.n
        self.fixed = problem.fixed_wing
        self.turns = tuple(next_headings(0, problem.turns))      # the problem's turn rule as offsets h' - h (mod 6)
        L = problem.elements.location
        self.w = problem.elements.weights
        self.E = self.w.size
        nbr = problem.structure.neighbours
        if not self.fixed:
            nbr = np.hstack([nbr, np.arange(self.n)[:, None]])  # slot 6: hover
        self.nbr = nbr
        self.H = nbr.shape[1]
        self.Hs = HEADING_SLOTS if self.fixed else 1
        self.valid = nbr >= 0
        self.nbr0 = np.where(self.valid, nbr, 0)
        # r[k-1, v] = uncovered mass seen from v at step k: one stacked matvec for all steps
        self.reward_op = sp.vstack([Lk.T for Lk in L], format="csr")
        self.pairwise = pairwise and self.K >= 2
        if self.pairwise:
            src = np.repeat(np.arange(self.n), self.H)[self.valid.ravel()]
            dst = nbr.ravel()[self.valid.ravel()]
            slots = np.flatnonzero(self.valid.ravel())
            blocks = []
            for k in range(self.K - 1):
                both = L[k][:, src].multiply(L[k + 1][:, dst]).tocsc()  # E x arcs: seen at k from v and at k+1 from v'
                blocks.append(_scatter_columns(both, slots, self.n * self.H).T)
            self.overlap_op = sp.vstack(blocks, format="csr")
            # one matvec gives the rewards and the overlaps
            self.joint_op = sp.vstack([self.reward_op, self.overlap_op], format="csr")
        # its own copy: state fixing kills pairs in place (:meth:`kill_states`), never the problem's
        self._set_alive(problem.structure.alive.reshape(self.K, self.n, self.Hs).copy())
        # 0 / -inf penalties instead of masks, and flat gather indices, for the hot DP loop
        self.move_pen = np.where(self.valid, 0.0, NEG)
        heads = np.arange(6)[None, :] if self.fixed else np.zeros((1, self.H), dtype=np.int64)
        self.flat_next = (self.nbr0 * self.Hs + heads).ravel()
        self.flat_node = self.nbr0.ravel()
        self.columns = [Lk.tocsc() for Lk in L]
        # heading-in -> allowed heading-out table for fixed wing
        if self.fixed:
            self.turn_cols = [np.array([next_headings(h, (t,))[0] for h in range(6)]) for t in self.turns]
        self.turns_arr = np.array(self.turns, dtype=np.int64)
        # allowed[h_in, h_out]: the turn rule as a table (h_in = 6: no heading yet, any direction)
        self.allowed = np.zeros((HEADING_SLOTS, self.H), dtype=np.bool_)
        if self.fixed:
            for h in range(HEADING_SLOTS):
                self.allowed[h, next_headings(h, self.turns)] = True
        self._moves: dict = {}
        self._heads = [next_headings(h, self.turns) for h in range(HEADING_SLOTS)]
        self._mark = np.zeros(self.E, dtype=bool)
        self._kernel_arrays: dict | None = None         # built on first use (kernel_arrays)
        # what the compiled DP reads: the moves, the aliveness penalties, the turn rule, every node as its cone
        self._dp_nbr = self.nbr.astype(np.int64)
        self._turn_next = np.array([[(h + t) % 6 for t in self.turns] for h in range(HEADING_SLOTS)], dtype=np.int64)
        self._all_nodes = np.arange(self.n, dtype=np.int64)
        self._all_layers = np.full(self.K + 2, self.n, dtype=np.int64)

    def with_weights(self, w: np.ndarray) -> StateBound:
        """The same operators on the weights ``w`` (one per element): none of them depends on the weights, so a
        search on a re-weighted map (a pricing problem) skips rebuilding them (about 18 ms at dense K = 12)."""
        out = copy.copy(self)
        out.w = np.ascontiguousarray(w, dtype=np.float64)
        out._mark = np.zeros(self.E, dtype=bool)
        return out

    def with_states(self, keep: np.ndarray) -> StateBound:
        """The same operators with the (step, state) pairs outside ``keep`` (``(K, n, Hs)`` bool) dead: no walk of the
        DP, the search or its roots passes through them (state fixing, :meth:`BranchAndBound._fix_states`), and the
        compiled DP skips a node none of whose states lives at a step."""
        keep = np.asarray(keep, dtype=bool).reshape(self.alive.shape)
        out = copy.copy(self)
        out._set_alive(self.alive & keep)
        out._kernel_arrays = None
        out._mark = np.zeros(self.E, dtype=bool)
        return out

    def _set_alive(self, alive: np.ndarray) -> None:
        """Take ``alive`` (``(K, n, Hs)`` bool, owned) and what the DPs derive from it: the 0 / -inf penalties and, per
        step, the nodes with a live state (``(K, n)``), which the compiled DP alone visits."""
        self.alive = alive
        self.alive_pen = np.where(alive, 0.0, NEG)
        self._dp_alive = np.ascontiguousarray(self.alive_pen, dtype=np.float64)
        self._dp_node_live = alive.any(axis=2)

    def kill_states(self, dead: np.ndarray) -> np.ndarray:
        """The (step, state) pairs ``dead`` (``(K, n, Hs)`` bool) die in place: every DP and compiled search on these
        operators, a running one included, sees it from its next pass (a search's state fixing against a better
        incumbent).  The arrays are shared with the copies :meth:`with_weights` made of these operators, not with
        those of :meth:`with_states`.  Returns the ``(K, n)`` node-steps that lost their last live state (a caller's
        DP buffers must hold ``-inf`` there, since the compiled DP skips them)."""
        dead = np.asarray(dead, dtype=bool).reshape(self.alive.shape)
        self.alive &= ~dead
        self.alive_pen[dead] = NEG
        self._dp_alive[dead] = NEG
        live = self.alive.any(axis=2)
        died = self._dp_node_live & ~live
        self._dp_node_live &= live
        return died

    def rewards(self, u: np.ndarray) -> np.ndarray:
        return (self.reward_op @ u).reshape(self.K, self.n)

    def value_to_go(self, u: np.ndarray, k_from: int, overlaps: bool = False):
        """``(V, r)``: ``V[k]`` is ``(n, Hs)``, the bound on what steps ``k+1..K`` can still add from a state at ``k``.

        ``V`` is indexed by step ``k`` (``k_from - 1 .. K``); ``r[k-1, v]`` is the gain of ``v`` at step ``k``.
        With ``overlaps``, ``(V, r, ov)``: ``ov[k-1, v, slot]`` is what the move out of ``v`` through ``slot``
        at step ``k`` sees again (``None`` without the pairwise bound), for :meth:`argmax_walk`.
        """
        K, n = self.K, self.n
        if self.pairwise:
            both = self.joint_op @ u
            r = both[:K * n].reshape(K, n)
            ov = both[K * n:].reshape(K - 1, n, self.H)
        else:
            r, ov = self.rewards(u), None
        if overlaps:
            V, r = self._backward(r, ov, k_from)
            return V, r, ov
        return self._backward(r, ov, k_from)

    def _backward(self, r, ov, k_from):
        K, n = self.K, self.n
        k_lo = max(k_from - 1, 0)
        if self.compiled:           # the numba version of the same pass (native.kernels._dp), on every node
            ov_flat = np.zeros(max(K - 1, 1) * n * self.H) if ov is None else \
                np.ascontiguousarray(ov, dtype=np.float64).reshape(-1)
            V = np.full((K + 1, n, self.Hs), NEG)
            kernel("dp")(V, np.ascontiguousarray(r, dtype=np.float64).reshape(-1), ov_flat, self._dp_alive,
                         self._dp_node_live, self._dp_nbr, self._turn_next, self.fixed, n, self.H, K, k_lo - 1,
                         self._all_nodes, self._all_layers)
            return V, r
        V = {K: self.alive_pen[K - 1].copy()}
        for k in range(K - 1, max(k_from - 1, 0) - 1, -1):
            if k == 0:
                # step 0 exists only for a start state; no reward is counted at step 0
                V[0] = self._step(r[0], None, V[1], None)
                continue
            V[k] = self._step(r[k], None if ov is None else ov[k - 1], V[k + 1], self.alive_pen[k - 1])
        return V, r

    def _step(self, r_next, ov, V_next, alive_pen):
        """One backward DP step: best over the moves out of every state at step k."""
        G = (np.take(r_next, self.flat_node) + np.take(V_next, self.flat_next)).reshape(self.n, self.H)
        G += self.move_pen
        if ov is not None:
            G -= ov
        if self.fixed:
            Vk = np.empty((self.n, HEADING_SLOTS))
            c0, c1, *rest = self.turn_cols
            np.maximum(G[:, c0], G[:, c1], out=Vk[:, :6])
            for cols in rest:
                np.maximum(Vk[:, :6], G[:, cols], out=Vk[:, :6])
            Vk[:, NO_HEADING] = G.max(axis=1)
        else:
            Vk = G.max(axis=1, keepdims=True)
        if alive_pen is not None:
            Vk += alive_pen
        return Vk

    def root_values(self, V, r, rk: np.ndarray, rv: np.ndarray, rh: np.ndarray) -> np.ndarray:
        """The bound of each root state ``(rk[i], rv[i], rh[i])`` from one :meth:`value_to_go`: ``V[0]`` at a
        start state (step 0, which earns nothing), else the gain at step ``k0`` plus ``V[k0]``."""
        if isinstance(V, np.ndarray):                  # the compiled DP's (K + 1, n, Hs) array: one gather
            return V[rk, rv, rh] + np.where(rk > 0, r[np.maximum(rk - 1, 0), rv], 0.0)
        out = np.empty(rk.size)
        for k0 in np.unique(rk):
            sel = rk == k0
            col = np.asarray(V[k0])[rv[sel], rh[sel]]
            out[sel] = col if k0 == 0 else col + r[k0 - 1, rv[sel]]
        return out

    def argmax_walk(self, V, r, ov, k: int, v: int, h: int, prefix=()) -> list[tuple[int, int]] | None:
        """The walk the DP of :meth:`value_to_go` (``overlaps=True``) maximises from state ``(v, h)`` at step ``k``:
        ``prefix`` then its ``(step, node)`` waypoints to ``K`` (``None`` if no walk goes on).  Each move earns
        ``r[k, v'] - ov[k-1, v, slot]`` plus the value to go, so the walk's pairwise count equals the DP value
        (what a subgradient of the priced bound needs).  With ``ov=None`` the overlaps are not subtracted: the
        search's incumbent heuristic (the compiled search's ``_dp_incumbent`` follows the same rule).  The one
        "DP to walk" of the package: the bounds, the prices, the team search and the LP over walks ask it."""
        path = list(prefix)
        while k < self.K:
            best, arg = NEG, None
            hin = h if self.fixed else 0
            for slot in range(self.H):
                v2 = self.nbr[v, slot]
                if v2 < 0 or (self.fixed and not self.allowed[hin, slot]):
                    continue
                h2 = slot if self.fixed else 0
                val = V[k + 1][v2, h2]
                if val == NEG:
                    continue
                val += r[k, v2] - (ov[k - 1, v, slot] if k >= 1 and ov is not None else 0.0)
                if val > best:
                    best, arg = val, (int(v2), h2)
            if arg is None:
                return None
            k, (v, h) = k + 1, arg
            path.append((k, v))
        return path

    def moves(self, v: int, h: int) -> list[tuple[int, int]]:
        """Successor (node, heading) pairs; for a rotary wing the heading slot is 0 (memoised: the Python
        loops ask for a few states many times, the compiled search for none)."""
        key = (v, h if self.fixed else 0)
        out = self._moves.get(key)
        if out is None:
            row = self.nbr[v]
            if self.fixed:
                out = [(int(row[j]), j) for j in self._heads[h] if row[j] >= 0]
            else:
                out = [(int(row[j]), 0) for j in range(self.H) if row[j] >= 0]
            self._moves[key] = out
        return out

    def path_value(self, path) -> float:
        """Exact coverage of a walk given as ``(k, node)`` pairs: each element counted once."""
        cells = np.unique(np.concatenate([self.seen(k, v) for k, v in path])) if path else np.empty(0, int)
        return float(self.w[cells].sum())

    def runs(self, path) -> np.ndarray:
        """Per element: how often ``path`` sees it at a step after a step that did not (what the pairwise DP counts)."""
        out = np.zeros(self.E)
        mark = self._mark                  # all False between calls: marks the previous step's elements
        prev_k, prev = None, None
        for k, v in path:
            cur = self.seen(k, v)
            if prev_k == k - 1:
                mark[prev] = True
                out[cur[~mark[cur]]] += 1
                mark[prev] = False
            else:
                out[cur] += 1
            prev_k, prev = k, cur
        return out

    def seen(self, k: int, v: int) -> np.ndarray:
        c = self.columns[k - 1]
        return c.indices[c.indptr[v]:c.indptr[v + 1]]

    def kernel_arrays(self) -> dict:
        """The operators as flat int64/float64 arrays for the compiled search (:mod:`uavsearch.native.kernels`).

        ``seen_ptr/seen_idx``: the elements seen from ``(k, v)`` at position ``(k-1) n + v``; ``rew_*``: the
        reward operator's CSR (row ``(k-1) n + v``); ``ov_*``: the overlap operator's CSR (row
        ``((k-1) n + v) H + slot``, steps ``1..K-1``); ``*_t_*``: their columns (CSC), for updates by element;
        ``allowed[h_in, slot]`` and ``turn_next[h_in, i]``: the turn rule (fixed wing).
        """
        if self._kernel_arrays is None:
            i64 = np.int64
            ptrs, idxs, off = [np.zeros(1, dtype=i64)], [], 0
            for c in self.columns:
                ptrs.append(c.indptr[1:].astype(i64) + off)
                idxs.append(c.indices.astype(i64))
                off += c.indptr[-1]
            rew = self.reward_op
            rew_t = rew.tocsc()
            if self.pairwise:
                ov, ov_t = self.overlap_op, self.overlap_op.tocsc()
                ov_arrays = (ov.indptr.astype(i64), ov.indices.astype(i64), ov.data.astype(np.float64))
                ov_t_arrays = (ov_t.indptr.astype(i64), ov_t.indices.astype(i64), ov_t.data.astype(np.float64))
            else:
                ov_arrays = (np.zeros(1, dtype=i64), np.zeros(0, dtype=i64), np.zeros(0))
                ov_t_arrays = (np.zeros(self.E + 1, dtype=i64), np.zeros(0, dtype=i64), np.zeros(0))
            self._kernel_arrays = dict(
                nbr=self._dp_nbr, allowed=self.allowed, turns=self.turns_arr.astype(i64), alive_pen=self._dp_alive,
                node_live=self._dp_node_live,
                seen_ptr=np.concatenate(ptrs), seen_idx=np.concatenate(idxs) if idxs else np.zeros(0, dtype=i64),
                rew_ptr=rew.indptr.astype(i64), rew_idx=rew.indices.astype(i64), rew_val=rew.data.astype(np.float64),
                ov_ptr=ov_arrays[0], ov_idx=ov_arrays[1], ov_val=ov_arrays[2],
                rew_t_ptr=rew_t.indptr.astype(i64), rew_t_idx=rew_t.indices.astype(i64),
                rew_t_val=rew_t.data.astype(np.float64),
                ov_t_ptr=ov_t_arrays[0], ov_t_idx=ov_t_arrays[1], ov_t_val=ov_t_arrays[2],
                turn_next=self._turn_next)
        return self._kernel_arrays


class StepSize:
    """Step lengths of the subgradient method on the Lagrangian prices: Polyak's ``theta (b - target) / |g|^2``
    toward the incumbent ``target``, with ``theta`` multiplied by ``shrink`` after ``patience`` steps that did
    not lower the best bound (Held, Wolfe and Crowder's rule).

    The default (``theta = 2``, halved after 5 steps in vain) against the first rule (``theta = 1``, times 0.7
    after every step in vain), both with the DP's exact argmax walks, on dense K = 20 after node fixing:
    root bound 4.2-4.5 % above the optimum in 200 steps, against 6.4-7.1 %.
    """

    #: the named step rules: Held, Wolfe and Crowder's (the default), and shrinking after every step in vain (for a
    #: few steps at a node, and the fixing's root prices)
    RULES = {"held-wolfe-crowder": {"theta": 2.0, "patience": 5, "shrink": 0.5},
             "shrink-every-miss": {"theta": 1.0, "patience": 1, "shrink": 0.7}}

    def __init__(self, theta: float = 2.0, patience: int = 5, shrink: float = 0.5) -> None:
        self.theta, self.patience, self.shrink = theta, patience, shrink
        self._bad = 0

    @classmethod
    def rule(cls, name: str) -> StepSize:
        """A fresh step-length rule by name (:attr:`RULES`)."""
        return cls(**cls.RULES[name])

    def record(self, improved: bool) -> None:
        if improved:
            self._bad = 0
            return
        self._bad += 1
        if self._bad >= self.patience:
            self.theta *= self.shrink
            self._bad = 0

    def length(self, bound: float, target: float, norm: float) -> float:
        return self.theta * (bound - target) / norm


class NoStep(Exception):
    """Raised by an ``evaluate`` of :func:`subgradient`: there is nothing to price (no walk from here)."""


def subgradient(lam: np.ndarray, upper: np.ndarray, evaluate, steps: StepSize, iterations: int, tol: float,
                target, stop=None):
    """The one subgradient method of the package, on Lagrangian prices ``0 <= lam <= upper``.

    ``evaluate(lam)`` returns ``(bound, g, extra)``: the bound at ``lam``, a subgradient (``None``: no step can be
    taken from here, e.g. no maximiser) and what the caller keeps with the best bound; it raises :class:`NoStep`
    when there is nothing to price (the method then stops and says so).  Each step is Polyak's toward
    ``target()`` (the incumbent's value) with ``steps``' length rule, projected on the box; it stops after
    ``iterations``, at a zero subgradient, without a target (``-inf``), or when ``stop(bound, best bound)`` says
    so.  An improvement must exceed ``tol``.
    Returns ``(best bound, its prices, its extra, stopped by NoStep)``."""
    best_b, best_lam, best_extra = np.inf, lam, None
    for _ in range(iterations):
        try:
            b, g, extra = evaluate(lam)
        except NoStep:
            return best_b, best_lam, best_extra, True
        improved = b < best_b - tol
        if improved:
            best_b, best_lam, best_extra = b, lam, extra
        steps.record(improved)
        if g is None:
            break
        t = target()
        norm = float(g @ g)
        if norm == 0 or t == NEG or (stop is not None and stop(b, best_b)):
            break
        lam = np.clip(lam - steps.length(b, t, norm) * g, 0.0, upper)
    return best_b, best_lam, best_extra, False


def _scatter_columns(M: sp.csc_matrix, cols: np.ndarray, ncols: int) -> sp.csc_matrix:
    """Place the columns of ``M`` at positions ``cols`` of a wider zero matrix."""
    M = M.tocsc()
    counts = np.zeros(ncols, dtype=np.int64)
    counts[cols] = np.diff(M.indptr)
    indptr = np.concatenate([[0], np.cumsum(counts)])
    return sp.csc_matrix((M.data, M.indices, indptr), shape=(M.shape[0], ncols))


# -- bounds through a (state, step) pair: the basis of bound-based state fixing -----------------------------------

class ThroughBounds:
    """Upper bounds on the coverage of every walk through each (state, step) pair, and the DP's best walk.

    ``bound[k-1, v, h]`` bounds ``sum_e w_e [walk covers e]`` over the feasible walks that are in
    state ``(v, h)`` at step ``k`` (``-inf`` where no walk is).  It is the forward longest path
    ``F`` (steps ``k0..k``, ending in the state) plus the backward one ``V`` (steps ``k+1..K``),
    both with the pairwise-overlap rewards of :class:`StateBound`::

        bound_k(s) = F_k(s) + V_k(s),   F_k(s') = max( max_{s -> s'} F_{k-1}(s) + r_k(v') - ov_{k-1}(v, s'),
                                                       r_k(v') if a walk may begin in s' at k )

    Valid because a walk's coverage is at most the sum of its pairwise increments, and that sum
    splits at step ``k`` into a prefix ending in ``s`` and a suffix leaving it.  With Lagrangian
    prices ``0 <= lam <= w`` the same holds for ``sum_e (w_e - lam_e) + bound[lam]``; the reported
    bound is the smaller of the plain and the priced one, the prices coming from a subgradient
    method on the root bound (``iterations``), whose argmax walks double as incumbents.
    """

    def __init__(self, problem, iterations: int = 40, traced_roots: int = 32, rollouts: int = 4,
                 bound: StateBound | None = None) -> None:
        # ``bound``: the problem's pairwise operators already built (a search's), else built here
        bm = StateBound(problem, pairwise=True) if bound is None else bound
        if not bm.pairwise and bm.K >= 2:
            raise ValueError("ThroughBounds needs the pairwise operators")
        self.bm, self.problem = bm, problem
        K, n = bm.K, bm.n
        self.total = float(bm.w.sum())
        self.start_state = problem.start_nodes is not None
        self._arcs = state_arcs(bm)
        self.walk, self.walk_value = None, NEG
        w = bm.w
        V, r, ov = self._dp(w)
        plain = self._forward(r, ov) + self._stack(V)
        self.plain_root_bound = float(plain.max(initial=NEG))
        self._offer(self._trace(V, r, ov, traced_roots))
        for root in self._roots(V, r)[:rollouts]:
            self._offer(self._rollout(root))
        lam = self._prices(w, iterations)
        self.lam = w.copy() if lam is None else lam        # the root prices (w: no prices)
        B = plain
        if lam is not None:
            B = np.minimum(plain, self._priced(lam))
        B[~np.isfinite(B)] = NEG
        self.bound = B.reshape(K, n, bm.Hs)
        self.root_bound = float(B.max(initial=NEG))

    # -- the two passes ---------------------------------------------------------------------------------------
    def _priced(self, lam) -> np.ndarray:
        """``(K, n * Hs)``: the priced bound ``sum(w - lam) + F_lam + V_lam`` of every pair (prices ``0 <= lam <= w``)."""
        V, r, ov = self._dp(lam)
        return float((self.bm.w - lam).sum()) + self._forward(r, ov) + self._stack(V)

    def _dp(self, u):
        bm = self.bm
        V, r = bm.value_to_go(u, 0 if self.start_state else 1)
        if bm.pairwise:
            ov = (bm.overlap_op @ u).reshape(bm.K - 1, bm.n, bm.H)
        else:
            ov = np.zeros((max(bm.K - 1, 1), bm.n, bm.H))
        return V, r, ov

    def _stack(self, V) -> np.ndarray:
        bm = self.bm
        return np.stack([np.asarray(V[k]).reshape(bm.n * bm.Hs) for k in range(1, bm.K + 1)])

    def _forward(self, r, ov) -> np.ndarray:
        """``F[k-1, s]``: the best pairwise gain of a walk prefix that ends in state ``s`` at step ``k``."""
        return prefix_bounds(self.problem, self.bm, r, ov, self._arcs)

    # -- incumbents and prices --------------------------------------------------------------------------------
    def _roots(self, V, r):
        bm, p, K = self.bm, self.problem, self.bm.K
        if self.start_state:
            return [(0.0, 0, p.start_nodes[1], p.structure.start[1] if bm.fixed else 0)]
        h = NO_HEADING if bm.fixed else 0
        ks = np.arange(1, latest_start(K) + 1)
        alive = np.isfinite(np.stack([np.asarray(V[k])[:, h] for k in ks]))
        ki, rv = np.nonzero(alive)
        rk = ks[ki]
        vals = bm.root_values(V, r, rk, rv, np.full(rk.size, h))
        order = np.lexsort((-rv, -rk, -vals))         # best first; ties as a descending tuple sort
        return [(float(vals[i]), int(rk[i]), int(rv[i]), h) for i in order]

    def _trace(self, V, r, ov, m, roots=None):
        """The DP's argmax walks from the ``m`` best roots; returns the best by exact coverage."""
        bm = self.bm
        roots = self._roots(V, r) if roots is None else roots
        best, best_val = None, NEG
        for _, k, v, h in roots[:m]:
            path = bm.argmax_walk(V, r, ov, k, v, h, [(k, v)] if k > 0 else [])
            if path:
                val = self.value(path)
                if val > best_val:
                    best, best_val = path, val
        return best

    def _rollout(self, root):
        """Pilot method: from ``root``, step to the move whose exact new mass plus the DP bound on the
        mass still uncovered is largest, re-running the DP after every step."""
        bm, K = self.bm, self.bm.K
        _, k, v, h = root
        path = [(k, v)] if k > 0 else []
        u = bm.w.copy()
        if k > 0:
            u[bm.seen(k, v)] = 0.0
        while k < K:
            V, r = bm.value_to_go(u, k + 1)
            cand = NEG, None
            for v2, h2 in bm.moves(v, h):
                rest = V[k + 1][v2, h2 if bm.fixed else 0]
                if rest == NEG:
                    continue
                val = float(u[bm.seen(k + 1, v2)].sum()) + rest
                if val > cand[0]:
                    cand = val, (v2, h2)
            if cand[1] is None:
                return None
            k, (v, h) = k + 1, cand[1]
            path.append((k, v))
            u[bm.seen(k, v)] = 0.0
        return path

    def value(self, path) -> float:
        return self.bm.path_value(path)

    def _offer(self, path) -> None:
        if path:
            val = self.value(path)
            if val > self.walk_value:
                self.walk, self.walk_value = list(path), val

    def _prices(self, w, iterations):
        """Subgradient steps on the root bound ``sum(w - lam) + max_root DP_lam`` (Polyak step)."""
        if iterations <= 0:
            return None
        scale = max(self.total, 1e-300)

        def evaluate(lam):
            V, r, ov = self._dp(lam)
            roots = self._roots(V, r)
            if not roots:
                raise NoStep
            b = float((w - lam).sum()) + roots[0][0]
            path = self._trace(V, r, ov, 4, roots)
            if path is None:
                return b, None, None
            self._offer(path)
            return b, self.bm.runs(path) - 1.0, None

        best_b, best_lam, _, _ = subgradient(w.copy(), w, evaluate, StepSize.rule("shrink-every-miss"), iterations,
                                             1e-15 * scale, lambda: self.walk_value,
                                             lambda b, _best: b - self.walk_value <= 1e-12 * scale)
        return best_lam if best_b < np.inf else None

    def use_search_root(self, search) -> float:
        """Take the root work of a :class:`~uavsearch.native.search.BranchAndBound` on the same operators (after its
        ``prepare()``): its prices (100 subgradient steps on the DP's exact argmax walks, where this class's own are
        40 of the older rule) lower every pair's bound to the least of the bounds so far and the priced one, and its
        incumbent (greedy, beam and DP walks) is offered.  Returns the incumbent's value."""
        w = self.bm.w
        if search.best_path:
            self._offer(search.best_path)
        lam = np.asarray(search.lam, dtype=np.float64)
        if not np.array_equal(lam, w):
            priced = self._priced(lam)
            priced[~np.isfinite(priced)] = NEG
            self.bound = np.minimum(self.bound, priced.reshape(self.bound.shape))
            self.lam = lam
        self.root_bound = float(self.bound.max(initial=NEG))
        return self.walk_value

    def tighten_elementary(self, incumbent: float, labels: int, words: int, iterations: int,
                           rel_tol: float = 1e-9) -> dict:
        """Lower :attr:`bound` by the element-memory DP (:mod:`.elementary`): with the incumbent's value as the
        known walk, every state's bound becomes the least of the pairwise one and of each DSSR iteration's
        :meth:`~.elementary.ElementaryBound.through_values` (walks worth more than ``incumbent`` less
        ``2 rel_tol`` of the mass; the incumbent's own states keep a bound of at least its value).  Returns what
        the DP did; ``{}`` (bounds unchanged) when its labels would not fit in memory."""
        from .elementary import ElementaryBound, root_states

        try:
            eb = ElementaryBound(self.bm, labels=labels, words=words, problem=self.problem)
        except MemoryError:
            return {}
        lb = incumbent - 2 * rel_tol * max(self.total, 1e-300)
        through = self.bound.copy()                  # lowered in place by every DSSR round: never above the pairwise
        res = eb.dssr(self.bm.w, self.lam, root_states(self.problem, self.bm), iterations=iterations,
                      full_price=True, lb=lb, through=through)
        self.bound = through
        self.root_bound = min(self.root_bound, max(float(res.bound), incumbent))
        return {"memory": int(res.memory.size), "iterations": res.iterations, "labels": res.labels,
                "merges": res.merges, "seconds": res.seconds, "bound": float(res.bound)}

    def tighten_bidirectional(self, incumbent: float, labels: int, words: int, iterations: int,
                              rel_tol: float = 1e-9, k_mid: int | None = None, time_limit: float | None = None,
                              grow: int | None = None) -> dict:
        """Lower :attr:`bound` by the element-memory DP from both ends (:mod:`.bidirectional`): forward and backward
        labels joined at ``k_mid``, every state's bound the least of the pairwise one and of each DSSR iteration's
        :meth:`~.bidirectional.BidirectionalBound.through_values` (walks worth more than ``incumbent`` less ``2
        rel_tol`` of the mass).  A DSSR maximiser better than ``incumbent`` is offered as the incumbent (:attr:`walk`,
        :attr:`walk_value`; the caller fixes against it, and the bounds are valid for the walks better than it: the
        returned ``incumbent``).  Returns what the DP did; ``{}`` (bounds unchanged) when its
        labels would not fit in memory even with one word, or the horizon is too short to cut (``K < 2``).
        ``grow``: elements added to the memory per DSSR round (default :data:`~.elementary.GROW`).
        ``time_limit`` (seconds): DSSR stops between rounds when it is up, and the joins at every step run only when
        the time left is at least six rounds' worth (``joined_every_step`` in the record)."""
        from .bidirectional import BidirectionalBound

        if self.bm.K < 2:
            return {}
        bb = None
        while bb is None:
            try:
                bb = BidirectionalBound(self.bm, self.problem, labels=labels, words=words, k_mid=k_mid, full=True)
            except MemoryError:
                if words == 1:
                    return {}
                words //= 2                               # a large graph: less memory rather than none
        t0 = time.perf_counter()
        tol = 2 * rel_tol * max(self.total, 1e-300)
        through = self.bound.copy()
        # DSSR checks the clock after each round: its own share leaves room for the joins below
        dssr_limit = None if time_limit is None else time_limit / 2
        res = bb.dssr(self.bm.w, self.lam, iterations=iterations, lb=incumbent - tol, through=through,
                      time_limit=dssr_limit, **({} if grow is None else {"grow": int(grow)}))
        # a DSSR maximiser better than the incumbent is a real walk: the joins below prune against it
        if res.best_walk is not None and res.best_walk_value > incumbent:
            self._offer(res.best_walk)
            incumbent = max(incumbent, self.walk_value)
        # the memory DSSR grew at the middle step, joined at every step (the full-horizon passes cost
        # about five rounds at dense K = 16: run it when six rounds' worth of the time is left)
        rounds = [h[2] for h in res.history]
        last = rounds[-1] - (rounds[-2] if len(rounds) > 1 else 0.0) if rounds else 0.0
        joined = time_limit is None or time_limit - (time.perf_counter() - t0) >= 6 * last
        if joined:
            x = np.array(self.lam, dtype=np.float64)
            x[res.memory] = self.bm.w[res.memory]
            np.minimum(through, bb.through_all(self.bm.w, x, res.memory, incumbent - tol), out=through)
        self.bound = through
        self.root_bound = min(self.root_bound, max(float(res.bound), incumbent))
        return {"memory": int(res.memory.size), "words": words, "iterations": res.iterations,
                "labels": list(res.labels), "merges": list(res.merges), "seconds": res.seconds,
                "bound": float(res.bound), "k_mid": res.k_mid, "incumbent": float(incumbent),
                "joined_every_step": bool(joined), "seconds_total": time.perf_counter() - t0}

    def keep(self, incumbent: float, rel_tol: float = 1e-9) -> np.ndarray:
        """``(K, n, Hs)`` bool: the pairs whose bound reaches ``incumbent`` (less ``rel_tol`` of the total mass)."""
        return self.bound >= incumbent - rel_tol * max(self.total, 1e-300)


def state_arcs(bm):
    """The moves of the state graph as arrays ``(source state, source node, neighbour slot, node)``: every
    ``(v, h_in) -> (v', slot)`` the turn rule allows (a rotary wing's state is its node)."""
    n, H = bm.n, bm.H
    src_node = np.repeat(np.arange(n), H)
    slot = np.tile(np.arange(H), n)
    ok = bm.valid.ravel()
    src_node, slot, dst_node = src_node[ok], slot[ok], bm.nbr.ravel()[ok]
    if bm.fixed:
        allowed = np.zeros((HEADING_SLOTS, 6), dtype=bool)
        for hin in range(HEADING_SLOTS):
            allowed[hin, next_headings(hin, bm.turns)] = True
        hin = np.repeat(np.arange(HEADING_SLOTS), src_node.size)
        src_node, slot, dst_node = (np.tile(a, HEADING_SLOTS) for a in (src_node, slot, dst_node))
        keep = allowed[hin, slot]
        src_node, slot, dst_node, hin = src_node[keep], slot[keep], dst_node[keep], hin[keep]
        return (src_node * HEADING_SLOTS + hin, src_node, slot, dst_node)
    return (src_node, src_node, slot, dst_node)


def prefix_bounds(problem, bm, r, ov, arcs=None, seed=None) -> np.ndarray:
    """``F[k-1, s]``: the best pairwise gain (rewards ``r``, overlaps ``ov`` of some weights) of a walk prefix that
    ends in state ``s = v * Hs + h`` at step ``k``: a start state at step 0, or a free start up to the latest start;
    ``-inf`` where no prefix ends.  The forward half of :class:`ThroughBounds`, and the completion bound of the
    element-memory DP's labels.

    ``seed = (k_s, F_s)``: the prefixes up to step ``k_s`` are bounded by ``F_s`` (``n * Hs``; the forward labels of
    :mod:`.bidirectional`) instead, and the recursion (free starts after ``k_s`` included) runs from there; the rows
    before ``k_s`` are ``-inf``."""
    arcs = state_arcs(bm) if arcs is None else arcs
    start_state = problem.start_nodes is not None
    p = problem
    K, n, Hs = bm.K, bm.n, bm.Hs
    src, src_node, slot, dst_node = arcs   # source state, source node, neighbour slot, node
    dst = dst_node * Hs + (slot if bm.fixed else 0)
    alive_pen = bm.alive_pen.reshape(K, n * Hs)
    begin = np.arange(n) * Hs + (NO_HEADING if bm.fixed else 0)
    latest = latest_start(K)
    F = np.full((K, n * Hs), NEG)
    first = 1
    if seed is not None:
        k_s, F_s = seed
        F[k_s - 1] = F_s
        first = k_s
    elif start_state:
        s0 = p.start_nodes[1] * Hs + (p.structure.start[1] if bm.fixed else 0)
        at = src == s0
        np.maximum.at(F[0], dst[at], r[0, dst_node[at]])
    else:
        F[0, begin] = r[0]
    if seed is None:
        F[0] += alive_pen[0]
    for k0 in range(first, K):
        cand = F[k0 - 1][src] + r[k0, dst_node] - (ov[k0 - 1, src_node, slot] if bm.pairwise else 0.0)
        np.maximum.at(F[k0], dst, cand)
        if not start_state and k0 + 1 <= latest:
            F[k0, begin] = np.maximum(F[k0, begin], r[k0])
        F[k0] += alive_pen[k0]
    return F
