"""Elements and the location matrix ``L`` (Sect. 3.4, Fig. 4), from a drifting map or a particle cloud.

One element per cell with positive prior mass whose drifting trajectory enters
the FOV of some model node during the horizon; its reward is ``w_e = pc_0(c)``.
``L^k`` (``E x n``) has ``l^k_{e,v} = 1`` iff element ``e`` is in ``FOV(v)`` at
planning step ``k``.  Because the drift is a shift, ``L^k`` is the FOV matrix
with its rows taken at the elements' positions at step ``k``; mass that left
the grid gives an empty row.

With a particle cloud (:mod:`uavsearch.scenario.particles`) an element is a particle, or a group of
particles that every FOV sees alike at every step (:func:`particle_elements`), with the summed weight.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp


@dataclass(frozen=True, eq=False)
class Elements:
    cells: np.ndarray            # (E,) initial cell, row-major c = iy * nx + ix (particles: first particle of the group)
    weights: np.ndarray          # (E,) w_e = pc_0(c)
    location: tuple[sp.csr_matrix, ...]  # L^1..L^K, each (E, n)

    @property
    def num_elements(self) -> int:
        return int(self.cells.size)

    def on_nodes(self, columns: np.ndarray, merge: bool) -> Elements:
        """The elements as seen by a subset of the nodes (columns of ``L``): elements no kept node sees are
        dropped, and with ``merge`` those the kept nodes see alike become one."""
        location = tuple(L[:, columns].tocsr() for L in self.location)
        C = sp.hstack(location, format="csr")
        if merge:
            _, w, group = merge_identical_rows(C, self.weights)
            ids = np.flatnonzero(group >= 0)
            keep = np.full(w.size, -1, dtype=np.int64)
            keep[group[ids][::-1]] = ids[::-1]
        else:
            keep = np.flatnonzero(np.diff(C.indptr) > 0)
            w = self.weights[keep]
        out = tuple(L[keep].tocsr() for L in location)
        for L in out:
            L.sort_indices()
        return Elements(cells=self.cells[keep], weights=np.asarray(w, dtype=np.float64), location=out)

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


def particle_elements(cloud, node_xy: np.ndarray, sensor, K: int, time_offset: int, extent: tuple[float, float],
                      merge: bool = True) -> Elements:
    """Elements of a particle cloud: ``l^k_{p,v} = 1`` iff particle ``p`` is inside the area and within the FOV
    of node ``v`` at step ``time_offset + k``.  ``merge`` groups particles whose rows of ``[L^1 ... L^K]`` are
    identical into one element with the summed weight (exact: the objective only sees the cover sets).
    ``cells`` holds each element's (first) particle."""
    from scipy.spatial import cKDTree

    P, n = cloud.size, node_xy.shape[0]
    radius = sensor.fov_radius
    tree = cKDTree(node_xy)
    blocks = []
    for k in range(1, K + 1):
        x, y = cloud.at(time_offset + k)
        ok = np.flatnonzero(cloud.inside(time_offset + k, extent))
        pts = np.column_stack([x[ok], y[ok]])
        near = tree.query_ball_point(pts, r=radius * (1 + 1e-9) + 1e-12) if ok.size else []
        rows = np.repeat(ok, [len(c) for c in near]) if ok.size else np.empty(0, np.int64)
        cols = np.fromiter((v for c in near for v in c), dtype=np.int64, count=int(rows.size))
        d = np.hypot(x[rows] - node_xy[cols, 0], y[rows] - node_xy[cols, 1])
        inside = sensor.in_fov(d)                               # the same test as the map's FOV matrix
        Lk = sp.csr_matrix((np.ones(int(inside.sum())), (rows[inside], cols[inside])), shape=(P, n))
        Lk.sort_indices()
        blocks.append(Lk)
    every = Elements(cells=np.arange(P, dtype=np.int64), weights=np.asarray(cloud.weight, dtype=np.float64),
                     location=tuple(blocks))
    return every.on_nodes(np.arange(n), merge)


def merge_identical_rows(C: sp.csr_matrix, weights: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """Merge rows of ``C`` with the same sparsity pattern (elements with identical cover sets).

    Returns ``(C_merged, summed_weights, group)`` where ``group[e]`` is the merged row of element
    ``e``.  Empty rows (elements no feasible walk can see) are dropped (``group = -1``).

    >>> C = sp.csr_matrix(np.array([[1, 0, 1], [1, 0, 1], [0, 1, 0], [0, 0, 0]]))
    >>> M, w, g = merge_identical_rows(C, np.array([0.1, 0.2, 0.3, 0.4]))
    >>> M.toarray().tolist(), w.tolist(), g.tolist()
    ([[1, 0, 1], [0, 1, 0]], [0.30000000000000004, 0.3], [0, 0, 1, -1])
    """
    C = C.tocsr()
    C.sort_indices()
    keys = {}
    group = np.full(C.shape[0], -1, dtype=np.int64)
    ip, ix = C.indptr, C.indices
    first = []
    for e in range(C.shape[0]):  # one dictionary look-up per row (rows, not nonzeros)
        if ip[e] == ip[e + 1]:
            continue
        key = ix[ip[e]:ip[e + 1]].tobytes()
        g = keys.get(key)
        if g is None:
            g = keys[key] = len(first)
            first.append(e)
        group[e] = g
    merged = C[first]
    merged.data[:] = 1.0
    ok = group >= 0
    w = np.bincount(group[ok], weights=weights[ok], minlength=len(first))
    return merged.tocsr(), w, group
