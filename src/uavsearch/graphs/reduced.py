"""The reduced graph ``G`` (Sect. 3.2), with NetworkX (the fixed-wing line graph, which needs the
turn rule, is :func:`uavsearch.problem.kinematics.fixed_wing_line_graph`).

Paper trap: Sect. 3.2 keeps node ``v`` if ``sum_c pg_k(v, c) >= tau`` for some
``k``.  That sum is not weighted by the map, so every interior node has the
same value and the test removes nothing but the border.  We weight it:
``v`` is kept iff ``max_k sum_c pc_k(c) [c in FOV(v)] >= tau``, the mass the
planning sensor could see from ``v`` at some step of the horizon (see
docs/decisions.md).
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import scipy.sparse as sp

from .lattice import DIRECTIONS, HexLattice

def reduced_node_set(rewards: np.ndarray, tau: float) -> np.ndarray:
    """Lattice ids ``v`` with ``max_k rewards[k, v] >= tau`` (map-weighted Sect. 3.2 test).

    >>> reduced_node_set(np.array([[0.0, 0.2, 0.01], [0.0, 0.0, 0.3]]), 0.1)
    array([1, 2])
    """
    return np.flatnonzero(rewards.max(axis=0) >= tau)


def dilate(lattice: HexLattice, nodes: np.ndarray, steps: int) -> np.ndarray:
    """Lattice ids within ``steps`` lattice moves of ``nodes`` (multi-source breadth-first growth)."""
    member = np.zeros(lattice.num_nodes, dtype=bool)
    member[np.asarray(nodes, dtype=np.int64)] = True
    nbr = lattice.neighbours()
    valid = nbr >= 0
    safe = np.where(valid, nbr, 0)
    for _ in range(max(0, int(steps))):
        grown = member | (member[safe] & valid).any(axis=1)
        if grown.sum() == member.sum():
            break
        member = grown
    return np.flatnonzero(member)


def dilate_in_time(lattice: HexLattice, seen: np.ndarray) -> np.ndarray:
    """``useful[k, v]``: node ``v`` lies within ``|k - j|`` lattice moves of a node that ``seen[j]`` marks, for some
    step ``j`` -- the (step, node) pairs of every walk that passes a marked (step, node) pair, since a walk moves at
    most one lattice move a step.  Two sweeps of one-move growth (forward in time and backward), ``O(K n)``.

    >>> from uavsearch.graphs import hex_lattice
    >>> lat = hex_lattice(40.0, 8.0, 4.0)
    >>> seen = np.zeros((3, lat.num_nodes), dtype=bool); seen[1, 0] = True
    >>> u = dilate_in_time(lat, seen)
    >>> bool(u[1, 0]), int(u[1].sum()), int(u[0].sum()) == int(u[2].sum()) == int(dilate(lat, [0], 1).size)
    (True, 1, True)
    """
    seen = np.asarray(seen, dtype=bool)
    nbr = lattice.neighbours()
    valid = nbr >= 0
    safe = np.where(valid, nbr, 0)
    useful = seen.copy()
    for order in (range(seen.shape[0]), range(seen.shape[0] - 1, -1, -1)):
        cur = np.zeros(seen.shape[1], dtype=bool)
        for k in order:
            cur = seen[k] | cur | (cur[safe] & valid).any(axis=1)
            useful[k] |= cur
    return useful


def platform_graph(lattice: HexLattice, nodes: np.ndarray, rotary: bool) -> nx.DiGraph:
    """Directed graph on ``nodes``: an arc to each lattice neighbour in ``nodes``.

    Arcs carry their ``heading`` (0..5).  A rotary-wing graph adds a hover
    self-loop (``heading=None``) at every node.  Node attributes: ``x, y, q, r``.
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    member = np.zeros(lattice.num_nodes, dtype=bool)
    member[nodes] = True
    nbr = lattice.neighbours()[nodes]  # (n, 6)
    ok = (nbr >= 0) & member[np.where(nbr >= 0, nbr, 0)]
    src = np.broadcast_to(nodes[:, None], nbr.shape)[ok]
    heading = np.broadcast_to(np.arange(6)[None, :], nbr.shape)[ok]
    G = nx.DiGraph()
    xs, ys = lattice.x, lattice.y
    G.add_nodes_from(
        (int(v), {"x": float(xs[v]), "y": float(ys[v]), "q": int(lattice.q[v]), "r": int(lattice.r[v])}) for v in nodes
    )
    G.add_edges_from((int(u), int(v), {"heading": int(h)}) for u, v, h in zip(src, nbr[ok], heading))
    if rotary:
        G.add_edges_from((int(v), int(v), {"heading": None}) for v in nodes)
    G.graph["rotary"] = rotary
    return G


def adjacency_matrix(G: nx.DiGraph, nodelist: list[int]) -> sp.csr_matrix:
    """The binary adjacency matrix ``A`` (``a_vv = 1`` only for a hover loop)."""
    return nx.to_scipy_sparse_array(G, nodelist=nodelist, weight=None, format="csr", dtype=np.float64).tocsr()


__all__ = [
    "DIRECTIONS", "adjacency_matrix", "dilate", "platform_graph", "reduced_node_set",
]
