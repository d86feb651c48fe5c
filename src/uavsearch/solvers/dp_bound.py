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

import numpy as np
import scipy.sparse as sp

from ..graphs.reduced import FIXED_WING_TURNS
from ..problem.kinematics import NO_HEADING, WalkStructure
from . import _dp_kernels

NEG = -np.inf


class StateBound:
    """Precomputed operators; :meth:`value_to_go` runs the DP for a vector of uncovered weights."""

    def __init__(self, problem, turns: tuple[int, ...] = FIXED_WING_TURNS, pairwise: bool = True,
                 compiled: bool | None = None) -> None:
        self.compiled = _dp_kernels.HAVE_NUMBA if compiled is None else (compiled and _dp_kernels.HAVE_NUMBA)
        self.K, self.n = problem.K, problem.n
        self.fixed = problem.fixed_wing
        self.turns = tuple(sorted({t % 6 for t in turns}))
        L = problem.elements.location
        self.w = problem.elements.weights
        self.E = self.w.size
        nbr = problem.structure.neighbours
        if not self.fixed:
            nbr = np.hstack([nbr, np.arange(self.n)[:, None]])  # slot 6: hover
        self.nbr = nbr
        self.H = nbr.shape[1]
        self.Hs = 7 if self.fixed else 1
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
        structure = problem.structure
        if self.turns != tuple(sorted({t % 6 for t in structure.turns})):
            structure = WalkStructure(structure.neighbours, structure.reach, structure.fixed_wing, structure.start,
                                      tuple(turns))
        self.alive = structure.alive.reshape(self.K, self.n, self.Hs)
        # 0 / -inf penalties instead of masks, and flat gather indices, for the hot DP loop
        self.alive_pen = np.where(self.alive, 0.0, NEG)
        self.move_pen = np.where(self.valid, 0.0, NEG)
        heads = np.arange(6)[None, :] if self.fixed else np.zeros((1, self.H), dtype=np.int64)
        self.flat_next = (self.nbr0 * self.Hs + heads).ravel()
        self.flat_node = self.nbr0.ravel()
        self.columns = [Lk.tocsc() for Lk in L]
        # heading-in -> allowed heading-out table for fixed wing
        if self.fixed:
            self.turn_cols = [np.array([(h + t) % 6 for h in range(6)]) for t in self.turns]
        self.turns_arr = np.array(self.turns, dtype=np.int64)
        self._moves = self._move_table()

    def rewards(self, u: np.ndarray) -> np.ndarray:
        return (self.reward_op @ u).reshape(self.K, self.n)

    def value_to_go(self, u: np.ndarray, k_from: int):
        """``(V, r)``: ``V[k]`` is ``(n, Hs)``, the bound on what steps ``k+1..K`` can still add from a state at ``k``.

        ``V`` is indexed by step ``k`` (``k_from - 1 .. K``); ``r[k-1, v]`` is the gain of ``v`` at step ``k``.
        """
        K, n = self.K, self.n
        if self.pairwise:
            both = self.joint_op @ u
            r = both[:K * n].reshape(K, n)
            ov = both[K * n:].reshape(K - 1, n, self.H)
        else:
            r, ov = self.rewards(u), None
        k_lo = max(k_from - 1, 0)
        if self.compiled:
            ov_arr = ov if ov is not None else np.zeros((max(K - 1, 1), n, self.H))
            if self.fixed:
                V = _dp_kernels.kernel("dp_fixed_wing")(r, ov_arr, ov is not None, self.alive_pen, self.nbr,
                                                        self.turns_arr, k_lo, K)
            else:
                V = _dp_kernels.kernel("dp_rotary_wing")(r, ov_arr, ov is not None, self.alive_pen, self.nbr,
                                                         k_lo, K)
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
            Vk = np.empty((self.n, 7))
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

    def moves(self, v: int, h: int) -> list[tuple[int, int]]:
        """Successor (node, heading) pairs; for a rotary wing the heading slot is 0."""
        return self._moves[v][h if self.fixed else 0]

    def _move_table(self) -> list[list[list[tuple[int, int]]]]:
        nbr, valid = self.nbr.tolist(), self.valid.tolist()
        table = []
        for v in range(self.n):
            if not self.fixed:
                table.append([[(nbr[v][j], 0) for j in range(self.H) if valid[v][j]]])
                continue
            row = []
            for h in range(7):
                hs = range(6) if h == NO_HEADING else sorted({(h + t) % 6 for t in self.turns})
                row.append([(nbr[v][j], j) for j in hs if valid[v][j]])
            table.append(row)
        return table

    def seen(self, k: int, v: int) -> np.ndarray:
        c = self.columns[k - 1]
        return c.indices[c.indptr[v]:c.indptr[v + 1]]


def _scatter_columns(M: sp.csc_matrix, cols: np.ndarray, ncols: int) -> sp.csc_matrix:
    """Place the columns of ``M`` at positions ``cols`` of a wider zero matrix."""
    M = M.tocsc()
    counts = np.zeros(ncols, dtype=np.int64)
    counts[cols] = np.diff(M.indptr)
    indptr = np.concatenate([[0], np.cumsum(counts)])
    return sp.csc_matrix((M.data, M.indices, indptr), shape=(M.shape[0], ncols))
