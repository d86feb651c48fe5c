"""Elements and the location matrix ``L`` (Sect. 3.4, Fig. 4).

One element per cell with positive prior mass whose drifting trajectory enters
the FOV of some model node during the horizon; its reward is ``w_e = pc_0(c)``.
``L^k`` (``E x n``) has ``l^k_{e,v} = 1`` iff element ``e`` is in ``FOV(v)`` at
planning step ``k``.  Because the drift is a shift, ``L^k`` is the FOV matrix
with its rows taken at the elements' positions at step ``k``; mass that left
the grid gives an empty row.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp


@dataclass(frozen=True, eq=False)
class Elements:
    cells: np.ndarray            # (E,) initial cell, row-major c = iy * nx + ix
    weights: np.ndarray          # (E,) w_e = pc_0(c)
    location: tuple[sp.csr_matrix, ...]  # L^1..L^K, each (E, n)

    @property
    def num_elements(self) -> int:
        return int(self.cells.size)

    @cached_property
    def coverage(self) -> sp.csr_matrix:
        """``[L^1 ... L^K]``: ``(E, K n)``, column ``(k-1) n + v``; the left side of eq. (10)."""
        return sp.hstack(self.location, format="csr")


def build_elements(prior: np.ndarray, drift, fov: sp.csr_matrix, K: int, time_offset: int) -> Elements:
    """Elements of ``prior`` seen by the nodes of ``fov`` (``ncells x n``) in steps 1..K."""
    ny, nx = prior.shape
    cells = np.flatnonzero(prior.ravel() > 0)
    iy0, ix0 = np.divmod(cells, nx)
    blocks = []
    for k in range(1, K + 1):
        ix, iy = drift.shift_cells(ix0, iy0, time_offset + k)
        on = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        rows = np.where(on, iy * nx + ix, 0)
        Lk = fov[rows]
        if not on.all():
            Lk = sp.diags(on.astype(np.float64)) @ Lk
        blocks.append(Lk.tocsr())
    seen = np.zeros(cells.size, dtype=bool)
    for Lk in blocks:
        seen |= np.diff(Lk.indptr) > 0
    keep = np.flatnonzero(seen)
    location = tuple(Lk[keep].tocsr() for Lk in blocks)
    for Lk in location:
        Lk.sort_indices()
    return Elements(cells=cells[keep], weights=prior.ravel()[cells[keep]].astype(np.float64), location=location)
