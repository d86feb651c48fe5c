"""Compiled backward passes of the longest-path bound (numba); the numpy version in native.bounds is the fallback.

``V[k, v, h]`` is the best gain of steps ``k+1..K`` from state ``(v, h)`` at step ``k``
(``h`` = 0..5 heading in, 6 = no heading yet; a rotary wing has one slot).
"""

from __future__ import annotations

import numpy as np

from .jit import HAVE_NUMBA, load

__all__ = ["HAVE_NUMBA", "dp_fixed_wing", "dp_rotary_wing", "kernel"]


def kernel(name: str):
    """The compiled kernel ``name`` (``dp_fixed_wing`` or ``dp_rotary_wing``), by the one loader (:mod:`.jit`)."""
    return load(__name__, globals(), ("dp_fixed_wing", "dp_rotary_wing"))[name]


def dp_fixed_wing(r, ov, use_ov, alive_pen, nbr, turns, k_lo, K):
    n = nbr.shape[0]
    V = np.full((K + 1, n, 7), -np.inf)
    V[K] = alive_pen[K - 1]
    G = np.empty(6)
    for k in range(K - 1, k_lo - 1, -1):
        for v in range(n):
            best_any = -np.inf
            for h in range(6):
                j = nbr[v, h]
                if j < 0:
                    G[h] = -np.inf
                    continue
                g = r[k, j] + V[k + 1, j, h]
                if use_ov and k >= 1:
                    g -= ov[k - 1, v, h]
                G[h] = g
                if g > best_any:
                    best_any = g
            for hin in range(6):
                b = -np.inf
                for t in turns:
                    c = G[(hin + t) % 6]      # the turn rule (kinematics.next_headings), inlined for numba
                    if c > b:
                        b = c
                V[k, v, hin] = b + (alive_pen[k - 1, v, hin] if k >= 1 else 0.0)
            V[k, v, 6] = best_any + (alive_pen[k - 1, v, 6] if k >= 1 else 0.0)
    return V


def dp_rotary_wing(r, ov, use_ov, alive_pen, nbr, k_lo, K):
    n, H = nbr.shape
    V = np.full((K + 1, n, 1), -np.inf)
    V[K] = alive_pen[K - 1]
    for k in range(K - 1, k_lo - 1, -1):
        for v in range(n):
            best = -np.inf
            for h in range(H):
                j = nbr[v, h]
                if j < 0:
                    continue
                g = r[k, j] + V[k + 1, j, 0]
                if use_ov and k >= 1:
                    g -= ov[k - 1, v, h]
                if g > best:
                    best = g
            V[k, v, 0] = best + (alive_pen[k - 1, v, 0] if k >= 1 else 0.0)
    return V
