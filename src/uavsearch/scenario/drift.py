"""Conditionally deterministic target motion (eq. 1).

The transition ``d(c', c)`` is binary: every cell moves by a fixed whole number
of cells per time step.  Mass that leaves the grid is lost (the target has left
the search area).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Drift:
    """Drift of ``(dx, dy)`` cells per step; east (``+x``) by one cell is the paper's.

    >>> Drift().advance(np.array([[0.5, 0.5]]), 1)
    array([[0. , 0.5]])
    """

    dx: int = 1
    dy: int = 0

    def __post_init__(self) -> None:
        for name in ("dx", "dy"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise InputError(f"drift.{name}", value, "must be a whole number of cells per step")

    def shift_cells(self, ix: np.ndarray, iy: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
        """Cell indices after ``steps`` steps (possibly off the grid)."""
        return ix + steps * self.dx, iy + steps * self.dy

    def advance(self, pc: np.ndarray, steps: int = 1) -> np.ndarray:
        """Eq. (1) applied ``steps`` times to a map of shape ``(ny, nx)``."""
        ny, nx = pc.shape
        sx, sy = steps * self.dx, steps * self.dy
        out = np.zeros_like(pc)
        if abs(sx) >= nx or abs(sy) >= ny:
            return out
        src_y = slice(max(0, -sy), ny - max(0, sy))
        src_x = slice(max(0, -sx), nx - max(0, sx))
        dst_y = slice(max(0, sy), ny - max(0, -sy))
        dst_x = slice(max(0, sx), nx - max(0, -sx))
        out[dst_y, dst_x] = pc[src_y, src_x]
        return out
