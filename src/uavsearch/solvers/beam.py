"""Beam search for bnb's first incumbent (compiled; the issue-10 "better incumbents early").

From the earliest root states, step by step, every walk in the beam is extended by each move the turn rule
allows, and the ``width`` best extensions are kept, ranked by

    (mass the walk has covered, exactly) + V[k + 1](state),

where ``V`` is the pairwise longest-path bound on the whole map (the DP bnb runs at its root, before any
waypoint is fixed): an optimistic value to go that is the same for every walk in a state, so the ranking
is decided by what the walks have really covered.  Each walk's covered set is a row of booleans, so the
gain of a move is exact.  The best walk at step K is offered to bnb as an incumbent: a heuristic, it
changes which walk bnb starts from and what it prunes, never what it proves.

Measured (dense, free start, after node fixing; docs/solvers.md): at K = 30 a width of 1000 takes about
0.2 s and finds walks as good as 10 s of the depth-first search; at K = 14 it costs 0.01 s.
"""

from __future__ import annotations

import numpy as np

#: Walks kept per step; the covered sets take ``2 * width * E`` bytes, capped by :data:`BEAM_BYTES`.
BEAM_WIDTH = 1000
BEAM_BYTES = 64 << 20


def _beam(K, n, H, fixed, nbr, allowed, alive_pen, seen_ptr, seen_idx, w, V, k0, roots_v, roots_h, width, out):
    """The best walk's value; its nodes at steps ``k0..K`` are written to ``out[k0..K]`` (numba)."""
    E = w.shape[0]
    ncand = max(width * H, roots_v.shape[0])
    cov = np.zeros((width, E), dtype=np.bool_)
    ncov = np.zeros((width, E), dtype=np.bool_)
    val, nval = np.zeros(width), np.zeros(width)
    node, nnode = np.zeros(width, dtype=np.int64), np.zeros(width, dtype=np.int64)
    head, nhead = np.zeros(width, dtype=np.int64), np.zeros(width, dtype=np.int64)
    path, npath = np.zeros((width, K + 1), dtype=np.int64), np.zeros((width, K + 1), dtype=np.int64)
    size = min(width, roots_v.shape[0])
    for i in range(size):
        v = roots_v[i]
        node[i], head[i], path[i, k0] = v, roots_h[i], v
        if k0 > 0:                                   # a free start's first waypoint sees; step 0 does not
            p = (k0 - 1) * n + v
            for j in range(seen_ptr[p], seen_ptr[p + 1]):
                e = seen_idx[j]
                if not cov[i, e]:
                    cov[i, e] = True
                    val[i] += w[e]
    score = np.empty(ncand)
    parent = np.empty(ncand, dtype=np.int64)
    move = np.empty(ncand, dtype=np.int64)
    gain = np.empty(ncand)
    for k in range(k0, K):
        nc = 0
        for i in range(size):
            v, h = node[i], head[i]
            for slot in range(H):
                v2 = nbr[v, slot]
                if v2 < 0 or (fixed and not allowed[h, slot]):
                    continue
                h2 = slot if fixed else 0
                if alive_pen[k, v2, h2] < 0.0 or V[k + 1, v2, h2] == -np.inf:
                    continue
                g = 0.0
                p = k * n + v2
                for j in range(seen_ptr[p], seen_ptr[p + 1]):
                    if not cov[i, seen_idx[j]]:
                        g += w[seen_idx[j]]
                score[nc] = val[i] + g + V[k + 1, v2, h2]
                parent[nc], move[nc], gain[nc] = i, slot, g
                nc += 1
        if nc == 0:
            return -np.inf
        order = np.argsort(-score[:nc], kind="mergesort")          # stable: ties keep the roots' order
        m = min(width, nc)
        for t in range(m):
            c = order[t]
            i, slot = parent[c], move[c]
            v2 = nbr[node[i], slot]
            ncov[t, :] = cov[i, :]
            p = k * n + v2
            for j in range(seen_ptr[p], seen_ptr[p + 1]):
                ncov[t, seen_idx[j]] = True
            nval[t] = val[i] + gain[c]
            nnode[t], nhead[t] = v2, (slot if fixed else 0)
            npath[t, :] = path[i, :]
            npath[t, k + 1] = v2
        cov, ncov = ncov, cov
        val, nval = nval, val
        node, nnode = nnode, node
        head, nhead = nhead, head
        path, npath = npath, path
        size = m
    best = 0
    for i in range(1, size):
        if val[i] > val[best]:
            best = i
    out[:] = path[best, :]
    return val[best]


_kernel = None


def beam_walk(bb, V, r, width: int = BEAM_WIDTH) -> list[tuple[int, int]] | None:
    """The beam's best walk as ``(step, node)`` pairs for a :class:`~uavsearch.solvers.bnb.BranchAndBound`
    ``bb``, from its root states at the earliest start step; ``V, r`` is the compiled DP's plain bound on the
    whole map (``bb.bm.value_to_go(w, ...)``).  ``None`` without numba or without a walk."""
    global _kernel
    bm = bb.bm
    if width <= 0 or not bm.compiled or not isinstance(V, np.ndarray):
        return None
    if _kernel is None:
        from numba import njit

        _kernel = njit(cache=True)(_beam)
    width = int(max(8, min(width, BEAM_BYTES // max(2 * bm.E, 1))))
    sk, sv, sh = bb._start_arrays()
    if sk.size == 0:
        return None
    k0 = int(sk.min())
    sel = np.flatnonzero(sk == k0)
    first = V[k0, sv[sel], sh[sel]] + (r[k0 - 1, sv[sel]] if k0 > 0 else 0.0)
    sel = sel[np.argsort(-first, kind="stable")]
    a = bm.kernel_arrays()
    out = np.zeros(bm.K + 1, dtype=np.int64)
    value = _kernel(bm.K, bm.n, bm.H, bm.fixed, a["nbr"], a["allowed"], a["alive_pen"], a["seen_ptr"],
                    a["seen_idx"], bm.w, V, k0, sv[sel].astype(np.int64), sh[sel].astype(np.int64), width, out)
    if not np.isfinite(value):
        return None
    return [(k, int(out[k])) for k in range(max(k0, 1), bm.K + 1)]


__all__ = ["BEAM_BYTES", "BEAM_WIDTH", "beam_walk"]
