"""The time-expanded walk structure: platform states, moves, and which (state, step) pairs can lie on a walk.

A fixed-wing state is ``(node, heading)``, the heading being that of the last
step (0..5), or ``NO_HEADING`` (6) at the first waypoint of a walk that did
not come from a known state; from there any first direction is allowed.  Moves
turn by one of ``turns`` (multiples of 60 degrees): ``(-1, 0, 1)`` is the
physical fixed wing (Definition 3.3 with the closed neighbourhood);
``(-1, 0, 1, 3)`` is what the printed constraint (14) allows.  A rotary-wing
state is the node alone; it moves to any of its 6 neighbours or hovers.

Walk rules shared by every formulation and solver (eqs. 11-17):

* a walk occupies consecutive planning steps ``k0..K`` (eq. 12); with a start
  state ``k0 = 1`` (eq. 16 with eq. 12 at ``k = 0``);
* node ``v`` may be occupied at step ``k`` only if ``r_{v,k} = 1`` (eq. 15);
* a walk has at least two waypoints when ``K >= 2`` (eq. 17).

Each rule is coded once, here, and every formulation, solver, planner and
check asks it:

* the turn rule: :func:`next_headings` (and :func:`turn_allowed`);
* the latest start of eq. (17): :func:`latest_start`;
* the heading of a step: :meth:`WalkStructure.step_heading` (model indices;
  :func:`uavsearch.graphs.lattice.heading_between` is the same geometry on
  lattice ids, for the planners that fly the whole lattice).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import networkx as nx
import numpy as np
import scipy.sparse as sp

from ..defaults import HEADING_SLOTS

NO_HEADING = HEADING_SLOTS - 1      # the slot of "no heading yet"
#: Allowed heading changes, in multiples of 60 degrees (Figs. 1-2, 5-6): the physical fixed wing.
FIXED_WING_TURNS = (-1, 0, 1)
#: Printed constraint (14) with a_vv = 0 also lets a fixed wing fly straight back.
PRINTED_14_TURNS = (-1, 0, 1, 3)


def check_turns(turns, field: str = "turns") -> tuple[int, ...]:
    """A turn rule given by a caller: distinct heading changes in multiples of 60 degrees (-3..3; 3 and -3 are
    both the 180-degree turn), at least one, as a sorted tuple."""
    from .. import validate

    items = validate.sequence(field, turns, lambda f, v: validate.integer(f, v, -3, 3), max_len=7)
    return tuple(sorted(set(items)))


def next_headings(heading: int | None, turns: tuple[int, ...] = FIXED_WING_TURNS) -> list[int]:
    """The turn rule: headings a fixed wing may take after flying ``heading`` (0..5).

    ``h' = h + t (mod 6)`` for ``t`` in ``turns``; with no heading yet (``None`` or
    ``NO_HEADING``: the free first waypoint of a walk) any of the 6 directions.

    >>> next_headings(0), next_headings(None), next_headings(2, PRINTED_14_TURNS)
    ([0, 1, 5], [0, 1, 2, 3, 4, 5], [1, 2, 3, 5])
    """
    if heading is None or heading == NO_HEADING:
        return list(range(6))
    return sorted({(heading + t) % 6 for t in turns})


def turn_allowed(h_in: int, h_out: int, turns: tuple[int, ...] = FIXED_WING_TURNS) -> bool:
    """``h_out`` may follow ``h_in`` (the turn rule of :func:`next_headings`)."""
    return h_out in next_headings(h_in, turns)


def fixed_wing_line_graph(G: nx.DiGraph, turns: tuple[int, ...] = FIXED_WING_TURNS) -> nx.DiGraph:
    """Line graph of ``G`` restricted to the allowed turns.

    Its nodes are the arcs ``(u, v)`` of ``G``, i.e. "at ``v`` with the heading
    of ``u -> v``"; ``(u, v) -> (v, w)`` is an arc iff the heading changes by one
    of ``turns`` (times 60 degrees).  A walk in it is a physically feasible
    fixed-wing walk (Definition 3.3).
    """
    loops = [(u, v) for u, v in G.edges if u == v]
    base = G.copy()
    base.remove_edges_from(loops)
    LG = nx.line_graph(base)
    heading = nx.get_edge_attributes(base, "heading")
    bad = [(a, b) for a, b in LG.edges if not turn_allowed(heading[a], heading[b], turns)]
    LG.remove_edges_from(bad)
    nx.set_node_attributes(LG, heading, "heading")
    return LG


def latest_start(K: int) -> int:
    """Latest step at which a free or relocating walk may begin: ``K - 1`` so that it has
    two waypoints (eq. 17), or 1 when ``K = 1``.

    >>> latest_start(6), latest_start(1)
    (5, 1)
    """
    return K - 1 if K >= 2 else 1


@dataclass(frozen=True, eq=False)
class WalkStructure:
    """Moves on the model nodes; ``neighbours[i, h]`` is the model index in heading ``h`` or -1."""

    neighbours: np.ndarray
    reach: np.ndarray                 # (K, n) bool, r_{v,k}
    fixed_wing: bool
    start: tuple[int, int] | None     # (v0, heading into v0) for a start state, else None
    turns: tuple[int, ...] = FIXED_WING_TURNS

    @property
    def K(self) -> int:
        return int(self.reach.shape[0])

    @property
    def num_nodes(self) -> int:
        return int(self.neighbours.shape[0])

    @property
    def headings_per_node(self) -> int:
        return HEADING_SLOTS if self.fixed_wing else 1

    @property
    def num_states(self) -> int:
        return self.num_nodes * self.headings_per_node

    def with_turns(self, turns: tuple[int, ...]) -> WalkStructure:
        """The same structure under another turn rule (``self`` if unchanged)."""
        if tuple(turns) == tuple(self.turns):
            return self
        return WalkStructure(self.neighbours, self.reach, self.fixed_wing, self.start, tuple(turns))

    @property
    def latest_start(self) -> int:
        """See :func:`latest_start`."""
        return latest_start(self.K)

    def step_heading(self, i: int, j: int) -> int | None:
        """Heading index (0..5) of the step between model nodes ``i -> j``; None for a hover or a non-step."""
        hits = np.flatnonzero(self.neighbours[i] == j)
        return int(hits[0]) if hits.size else None

    def state(self, node: int, heading: int) -> int:
        return node * self.headings_per_node + (heading if self.fixed_wing else 0)

    def moves(self, node: int, heading: int) -> list[tuple[int, int]]:
        """Allowed next ``(node, heading)`` pairs (hover has heading ``NO_HEADING`` for a rotary wing)."""
        if not self.fixed_wing:
            out = [(int(j), h) for h, j in enumerate(self.neighbours[node]) if j >= 0]
            return out + [(node, NO_HEADING)]
        hs = next_headings(heading, self.turns)
        return [(int(self.neighbours[node, h]), h) for h in hs if self.neighbours[node, h] >= 0]

    @cached_property
    def transitions(self) -> sp.csr_matrix:
        """Boolean ``(S, S)`` matrix of state moves (built without per-move Python loops)."""
        n, nbr = self.num_nodes, self.neighbours
        if not self.fixed_wing:
            src = np.repeat(np.arange(n), 6)
            dst = nbr.ravel()
            ok = dst >= 0
            rows = np.concatenate([src[ok], np.arange(n)])
            cols = np.concatenate([dst[ok], np.arange(n)])
        else:
            rows_l, cols_l = [], []
            node = np.arange(n)
            for h_in in range(HEADING_SLOTS):
                for h_out in next_headings(h_in, self.turns):
                    j = nbr[:, h_out]
                    ok = j >= 0
                    rows_l.append(node[ok] * 7 + h_in)
                    cols_l.append(j[ok] * 7 + h_out)
            rows, cols = np.concatenate(rows_l), np.concatenate(cols_l)
        S = self.num_states
        return sp.csr_matrix((np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(S, S))

    def _state_mask(self, node_mask: np.ndarray) -> np.ndarray:
        return np.repeat(node_mask, self.headings_per_node)

    def _start_states(self, k: int) -> np.ndarray:
        """States where a walk may begin at step ``k`` (1-based), for a free or relocation start."""
        S = np.zeros(self.num_states, dtype=bool)
        if self.start is None and k <= self.latest_start:
            nodes = np.flatnonzero(self.reach[k - 1])
            S[nodes * self.headings_per_node + (NO_HEADING if self.fixed_wing else 0)] = True
        return S

    @cached_property
    def alive(self) -> np.ndarray:
        """``(K, S)`` bool: state at step ``k`` lies on some complete feasible walk.

        Forward reachability from the start (or any start point) and backward
        completability to step ``K``; the basis of pruning and of the
        infeasibility check.
        """
        K, S = self.K, self.num_states
        T = self.transitions
        fwd = np.zeros((K, S), dtype=bool)
        if self.start is not None:
            v0, h0 = self.start
            init = np.zeros(S, dtype=bool)
            init[self.state(v0, h0 if self.fixed_wing else 0)] = True
            fwd[0] = (T.T @ init.astype(np.int8)) > 0
        fwd[0] = (fwd[0] | self._start_states(1)) & self._state_mask(self.reach[0])
        for k in range(1, K):
            step = (T.T @ fwd[k - 1].astype(np.int8)) > 0
            fwd[k] = (step | self._start_states(k + 1)) & self._state_mask(self.reach[k])
        bwd = np.zeros((K, S), dtype=bool)
        bwd[K - 1] = self._state_mask(self.reach[K - 1])
        for k in range(K - 2, -1, -1):
            bwd[k] = ((T @ bwd[k + 1].astype(np.int8)) > 0) & self._state_mask(self.reach[k])
        return fwd & bwd

    @property
    def has_walk(self) -> bool:
        return bool(self.alive.any())

    def alive_nodes(self) -> np.ndarray:
        """``(K, n)`` bool: node can be occupied at step ``k`` by some feasible walk."""
        return self.alive.reshape(self.K, self.num_nodes, self.headings_per_node).any(axis=2)
