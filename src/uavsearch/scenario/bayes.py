"""Map updates: prediction (eq. 1) and the Bayesian observation update (eqs. 4-5)."""

from __future__ import annotations

import numpy as np

from .drift import Drift


def glimpse_map(shape: tuple[int, int], cell_size: float, position: tuple[float, float], sensor,
                max_range: float = np.inf) -> np.ndarray:
    """``pg(o, c)`` for every cell ``c`` of a ``(ny, nx)`` grid (eq. 2, Sect. 5.1), zero beyond ``max_range``."""
    ny, nx = shape
    xs = (np.arange(nx) + 0.5) * cell_size - position[0]
    ys = (np.arange(ny) + 0.5) * cell_size - position[1]
    d = np.hypot(xs[None, :], ys[:, None])
    pg = sensor.glimpse(d)
    return pg if np.isinf(max_range) else np.where(d <= max_range + 1e-9, pg, 0.0)


def observe_nothing(pc: np.ndarray, pg: np.ndarray) -> np.ndarray:
    """Unnormalised map after an observation that did not detect the target.

    ``pc(c) (1 - pg(c))``: eq. (4) before the drift, with ``B = 1`` as in
    Sect. 2.4, so the map sums to the probability of not having detected yet.
    """
    return pc * (1.0 - pg)


def bayes_update(pc: np.ndarray, pg: np.ndarray, drift: Drift, normalise: bool = True) -> np.ndarray:
    """Eq. (4): ``pc_{k+1}(c) = B sum_c' d(c', c) pc_k(c') (1 - pg_k(o_k, c'))``.

    With ``normalise`` the coefficient ``B`` of eq. (5) is applied; without,
    ``B = 1`` (the unnormalised map used by the objective, eq. 7).

    >>> pc = np.array([[0.5, 0.5, 0.0]])
    >>> bayes_update(pc, np.array([[1.0, 0.0, 0.0]]), Drift(1, 0))
    array([[0., 0., 1.]])
    """
    miss = observe_nothing(pc, pg)
    if normalise:
        total = miss.sum()  # B^-1 of eq. (5)
        if total <= 0:
            raise ValueError("the observation leaves no probability mass: eq. (5) is undefined")
        miss = miss / total
    return drift.advance(miss, 1)
