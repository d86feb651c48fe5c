"""The reachability matrix ``R`` of eq. (8): relocation at speed ``s_reloc``.

A platform at point ``p0`` needs ``tau(v) = max(1, ceil(|p0 - v| / s_reloc))``
steps to reach node ``v``.  With ``k' = min_v tau(v)``, planning step ``k``
(1..K) is absolute step ``k' - 1 + k`` and ``r_{v,k} = [tau(v) <= k' - 1 + k]``.
(The paper writes "reachable in ``k' + k`` steps"; we count so that the nearest
nodes are open at the first planning step, which makes ``s_reloc = M`` the
free start of Sect. 5.1: every node open at ``k = 1``.)
"""

from __future__ import annotations

import math

import numpy as np


def relocation_steps(xy: np.ndarray, start: tuple[float, float] | None, relocation_speed: float) -> np.ndarray:
    """Steps ``tau(v)`` to reach each node; all ones for ``s_reloc = inf`` or no start."""
    if start is None or math.isinf(relocation_speed):
        return np.ones(len(xy), dtype=np.int64)
    dist = np.hypot(xy[:, 0] - start[0], xy[:, 1] - start[1])
    return np.maximum(1, np.ceil(dist / relocation_speed - 1e-12)).astype(np.int64)


def reachability_matrix(steps: np.ndarray, K: int) -> tuple[np.ndarray, int]:
    """``(R, k')``: ``R[k-1, v]`` is ``r_{v,k}`` of eq. (8) for ``k = 1..K``."""
    k_prime = int(steps.min())
    k = np.arange(1, K + 1)[:, None]
    return steps[None, :] <= k_prime - 1 + k, k_prime
