"""Beam search for bnb's first incumbent (compiled: good incumbents early).

From the earliest root states, step by step, every walk in the beam is extended by each move the turn rule
allows, and the ``width`` best extensions are kept, ranked by

    (mass the walk has covered, exactly) + V[k + 1](state),

where ``V`` is the pairwise longest-path bound on the whole map (the DP bnb runs at its root, before any
waypoint is fixed): an optimistic value to go that is the same for every walk in a state, so the ranking
is decided by what the walks have really covered.  Each walk's covered set is a row of booleans, so the
gain of a move is exact.  The best walk at step K is offered to bnb as an incumbent: a heuristic, it
changes which walk bnb starts from and what it prunes, never what it proves.

The loop itself is :func:`uavsearch.native.kernels.beam`.  Measured (dense, free start, after node
fixing; docs/solvers.md): at K = 30 a width of 1000 takes about 0.2 s and finds walks as good as 10 s of the
depth-first search; at K = 14 it costs 0.01 s.
"""

from __future__ import annotations

import numpy as np

#: Walks kept per step; the covered sets take ``2 * width * E`` bytes, capped by :data:`BEAM_BYTES`.
BEAM_WIDTH = 1000
BEAM_BYTES = 64 << 20


def beam_walk(bb, V, r, width: int = BEAM_WIDTH) -> list[tuple[int, int]] | None:
    """The beam's best walk as ``(step, node)`` pairs for a :class:`~uavsearch.solvers.bnb.BranchAndBound`
    ``bb``, from its root states at the earliest start step; ``V, r`` is the compiled DP's plain bound on the
    whole map (``bb.bm.value_to_go(w, ...)``).  ``None`` without numba or without a walk."""
    from .kernels import compiled

    bm = bb.bm
    if width <= 0 or not bm.compiled:             # compiled: V is the compiled DP's (K + 1, n, Hs) array
        return None
    width = int(max(8, min(width, BEAM_BYTES // max(2 * bm.E, 1))))
    sk, sv, sh = bb._start_arrays()
    if sk.size == 0:
        return None
    k0 = int(sk.min())
    sel = sk == k0
    roots = bb._ranked_roots((sk[sel], sv[sel], sh[sel]), V, r)      # best bound first
    if not roots:
        return None
    a = bm.kernel_arrays()
    out = np.zeros(bm.K + 1, dtype=np.int64)
    value = compiled("beam")(bm.K, bm.n, bm.H, bm.fixed, a["nbr"], a["allowed"], a["alive_pen"], a["seen_ptr"],
                             a["seen_idx"], bm.w, V, k0, np.array([v for _, _, v, _ in roots], dtype=np.int64),
                             np.array([h for _, _, _, h in roots], dtype=np.int64), width, out)
    if not np.isfinite(value):
        return None
    return [(k, int(out[k])) for k in range(max(k0, 1), bm.K + 1)]


__all__ = ["BEAM_BYTES", "BEAM_WIDTH", "beam_walk"]
