"""The hexagonal platform lattice (Sect. 3.1, Figs. 1-2).

Headings are multiples of ``gamma = 60`` degrees; heading ``h`` (0..5) points at
``60 h`` degrees from east.  Nodes carry axial coordinates ``(q, r)`` with
position ``origin + l (q + r/2, r sqrt(3)/2)``, so the neighbour in heading
``h`` is ``(q, r) + DIRECTIONS[h]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

#: Axial step of each heading 0, 60, ..., 300 degrees.
DIRECTIONS = np.array([(1, 0), (0, 1), (-1, 1), (-1, 0), (0, -1), (1, -1)], dtype=np.int64)
HEADINGS_DEG = tuple(60 * h for h in range(6))
ROW_HEIGHT = math.sqrt(3) / 2


@dataclass(frozen=True, eq=False)
class HexLattice:
    """A finite patch of the hexagonal lattice ``V'``.

    >>> lat = hex_lattice(20.0, 20.0, 4.0)
    >>> lat.num_nodes, int((lat.neighbours() >= 0).sum(axis=1).max())
    (33, 6)
    """

    spacing: float
    origin: tuple[float, float]
    q: np.ndarray
    r: np.ndarray

    def __post_init__(self) -> None:
        qmin, rmin = int(self.q.min()), int(self.r.min())
        shape = (int(self.q.max()) - qmin + 1, int(self.r.max()) - rmin + 1)
        index = np.full(shape, -1, dtype=np.int64)
        index[self.q - qmin, self.r - rmin] = np.arange(self.q.size)
        object.__setattr__(self, "_qmin", qmin)
        object.__setattr__(self, "_rmin", rmin)
        object.__setattr__(self, "_index", index)

    @property
    def num_nodes(self) -> int:
        return int(self.q.size)

    @property
    def x(self) -> np.ndarray:
        return self.origin[0] + self.spacing * (self.q + 0.5 * self.r)

    @property
    def y(self) -> np.ndarray:
        return self.origin[1] + self.spacing * ROW_HEIGHT * self.r

    @property
    def xy(self) -> np.ndarray:
        return np.column_stack([self.x, self.y])

    def node_at(self, q: np.ndarray | int, r: np.ndarray | int) -> np.ndarray:
        """Node ids at axial coordinates, -1 where there is no node (vectorised)."""
        qi = np.asarray(q, dtype=np.int64) - self._qmin
        ri = np.asarray(r, dtype=np.int64) - self._rmin
        shape = self._index.shape
        ok = (qi >= 0) & (qi < shape[0]) & (ri >= 0) & (ri < shape[1])
        out = np.full(np.broadcast(qi, ri).shape, -1, dtype=np.int64)
        out[ok] = self._index[qi[ok] if qi.ndim else qi, ri[ok] if ri.ndim else ri]
        return out

    def neighbours(self) -> np.ndarray:
        """``(num_nodes, 6)`` array: the neighbour in each heading, -1 off the lattice."""
        return self.node_at(self.q[:, None] + DIRECTIONS[None, :, 0], self.r[:, None] + DIRECTIONS[None, :, 1])

    def nearest(self, x: float, y: float) -> tuple[int, float]:
        """The node closest to ``(x, y)`` and its distance."""
        d = np.hypot(self.x - x, self.y - y)
        v = int(np.argmin(d))
        return v, float(d[v])

    def locate(self, x: float, y: float, field: str = "start") -> int:
        """The node whose hexagonal cell contains ``(x, y)``; an error off the lattice."""
        v, dist = self.nearest(x, y)
        if dist > self.spacing / math.sqrt(3) + 1e-9:  # hexagon circumradius
            raise InputError(
                field, (x, y),
                f"is not on the platform lattice (nearest node ({self.x[v]:.3f}, {self.y[v]:.3f}) "
                f"is {dist:.3f} away; the lattice covers x in [{self.x.min():.2f}, {self.x.max():.2f}], "
                f"y in [{self.y.min():.2f}, {self.y.max():.2f}])",
            )
        return v


def hex_lattice(width: float, height: float, spacing: float) -> HexLattice:
    """The lattice nodes inside ``[0, width] x [0, height]``, centred on the area."""
    if not spacing > 0:
        raise InputError("platform.speed", spacing, "lattice spacing must be > 0")
    dy = spacing * ROW_HEIGHT
    n_rows = int(math.floor(height / dy)) + 1
    y0 = (height - (n_rows - 1) * dy) / 2
    n_cols = int(math.floor(width / spacing)) + 1
    x0 = (width - (n_cols - 1) * spacing) / 2
    qs, rs = [], []
    for r in range(n_rows):  # one vectorised range per row
        lo = math.ceil((-x0) / spacing - r / 2 - 1e-9)
        hi = math.floor((width - x0) / spacing - r / 2 + 1e-9)
        q = np.arange(lo, hi + 1)
        qs.append(q)
        rs.append(np.full(q.size, r))
    q = np.concatenate(qs).astype(np.int64)
    r = np.concatenate(rs).astype(np.int64)
    if q.size == 0:
        raise InputError("grid", (width, height), f"is too small for a lattice of spacing {spacing}")
    return HexLattice(spacing=float(spacing), origin=(float(x0), float(y0)), q=q, r=r)


def heading_between(lattice: HexLattice, u: int, v: int) -> int | None:
    """The heading index of the lattice step ``u -> v``, or None if they are not neighbours."""
    dq, dr = int(lattice.q[v] - lattice.q[u]), int(lattice.r[v] - lattice.r[u])
    for h, (a, b) in enumerate(DIRECTIONS):
        if (a, b) == (dq, dr):
            return h
    return None
