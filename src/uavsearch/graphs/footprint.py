"""Sensor footprints on the target grid: which cells each lattice node sees.

The planning sensor of Sect. 3.3 sees cell ``c`` from node ``v`` iff the cell
centre is within the FOV radius (Definition 3.1).  The incidence is built for
all nodes at once from a box of candidate cell offsets (no per-node loop).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp


def fov_matrix(xy: np.ndarray, shape: tuple[int, int], cell_size: float, sensor) -> sp.csr_matrix:
    """Binary ``(ny*nx, len(xy))`` CSR matrix, entry ``(c, v)`` = 1 iff ``c in FOV(v)``.

    Cells are numbered row-major, ``c = iy * nx + ix``.
    """
    ny, nx = shape
    radius = sensor.fov_radius
    reach = int(math.ceil(radius / cell_size)) + 1
    # a disc wider than the grid sees no more than the grid: the box of offsets is clipped to it (a FOV radius of
    # 200 cells on a 36 x 28 grid built 160k offsets per node, 620 MB, for the same matrix)
    ox, oy = np.meshgrid(np.arange(-min(reach, nx + 1), min(reach, nx + 1) + 1),
                         np.arange(-min(reach, ny + 1), min(reach, ny + 1) + 1))
    ox, oy = ox.ravel(), oy.ravel()
    base_x = np.floor(xy[:, 0] / cell_size).astype(np.int64)
    base_y = np.floor(xy[:, 1] / cell_size).astype(np.int64)
    ix = base_x[:, None] + ox[None, :]
    iy = base_y[:, None] + oy[None, :]
    dist = np.hypot((ix + 0.5) * cell_size - xy[:, [0]], (iy + 0.5) * cell_size - xy[:, [1]])
    keep = sensor.in_fov(dist) & (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
    node = np.broadcast_to(np.arange(len(xy))[:, None], keep.shape)[keep]
    cell = iy[keep] * nx + ix[keep]
    data = np.ones(cell.size, dtype=np.float64)
    return sp.csr_matrix((data, (cell, node)), shape=(ny * nx, len(xy)))


def node_rewards(fov: sp.csr_matrix, maps: np.ndarray) -> np.ndarray:
    """``rewards[k, v] = sum_c pc_k(c) [c in FOV(v)]`` for a stack of maps ``(T, ny, nx)``."""
    flat = maps.reshape(maps.shape[0], -1)
    return np.asarray((fov.T @ flat.T).T)
