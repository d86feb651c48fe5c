"""The K-step-lookahead search-path problem on the reduced graph (Sect. 3.5).

:func:`build_problem` runs the pipeline scenario -> lattice -> FOV footprints ->
reduced graph -> reachability -> elements and ``L`` -> walk structure, and
checks that at least one feasible walk exists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import networkx as nx
import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from ..graphs.footprint import fov_matrix, node_rewards
from ..graphs.lattice import DIRECTIONS, HexLattice, hex_lattice
from ..graphs.reachability import reachability_matrix, relocation_steps
from ..graphs.reduced import adjacency_matrix, dilate_in_time, platform_graph, reduced_node_set
from ..scenario.scenario import Scenario
from .elements import Elements, build_elements, particle_elements
from .kinematics import FIXED_WING_TURNS, WalkStructure
from .start import FreeStart, Relocation, Start, StartState

#: Default reduced-graph threshold, relative to the map's total mass: a node "sees mass" if its FOV
#: holds at least ``tau * total mass`` at some step of the horizon.  The exact reduction then keeps the
#: (step k, node v) pairs within ``|k - j|`` lattice moves of a node that sees mass at step j
#: (``dilate_in_time``), so every walk through a node that sees mass survives: the reduction is exact
#: whenever the optimum is at least ``K * tau * total mass`` (any walk worth more passes a node that sees
#: mass at some step j, and its waypoint at step k lies within ``|k - j|`` moves of it); below that,
#: ``SearchProblem.reduction_may_cut`` says so.  ``tau = 0`` keeps the whole lattice.
DEFAULT_TAU = 1e-4


@dataclass(frozen=True, eq=False)
class SearchProblem:
    """Everything a formulation or a native solver needs; model nodes are indexed ``0..n-1``."""

    scenario: Scenario
    K: int
    start: Start
    tau: float
    lattice: HexLattice
    nodes: np.ndarray            # (n,) lattice ids of V (plus the start nodes), sorted
    graph: nx.DiGraph            # reduced graph G on lattice ids
    reach: np.ndarray            # (K, n) r_{v,k}
    time_offset: int             # planning step k is absolute step time_offset + k
    elements: Elements
    start_nodes: tuple[int, int] | None  # model indices (v_{-1}, v_0); v_{-1} = -1 for a rotary wing
    structure: WalkStructure
    timings: dict = field(default_factory=dict)
    #: the reduction keeps every walk worth at least this (0: nothing removed; inf: no guarantee)
    exact_above: float = 0.0

    def restricted(self, keep: np.ndarray) -> SearchProblem:
        """The same problem on the model nodes ``keep`` (bool, ``(n,)``); the start nodes are always kept.

        For a solver that has proved no walk through the other nodes can be optimal (bound-based
        fixing): the walks left are exactly the original walks that avoid the removed nodes.
        """
        keep = np.asarray(keep, dtype=bool).copy()
        if self.start_nodes is not None:
            keep[[v for v in self.start_nodes if v >= 0]] = True
        idx = np.flatnonzero(keep)
        lookup = np.full(self.n + 1, -1, dtype=np.int64)
        lookup[idx] = np.arange(idx.size)
        nbr = lookup[self.structure.neighbours[idx]]
        reach = self.reach[:, idx]
        nodes = self.nodes[idx]
        start_nodes = struct_start = None
        if self.start_nodes is not None:
            prev, v0 = self.start_nodes
            start_nodes = (int(lookup[prev]) if prev >= 0 else -1, int(lookup[v0]))
            struct_start = (start_nodes[1], self.structure.start[1])
        structure = WalkStructure(neighbours=nbr, reach=reach, fixed_wing=self.structure.fixed_wing,
                                  start=struct_start, turns=self.structure.turns)
        loc = tuple(L[:, idx].tocsr() for L in self.elements.location)
        seen = np.zeros(self.elements.num_elements, dtype=bool)
        for L in loc:
            seen |= np.diff(L.indptr) > 0
        rows = np.flatnonzero(seen)
        elements = Elements(cells=self.elements.cells[rows], weights=self.elements.weights[rows],
                            location=tuple(L[rows].tocsr() for L in loc))
        graph = self.graph.subgraph([int(v) for v in nodes]).copy()
        return SearchProblem(scenario=self.scenario, K=self.K, start=self.start, tau=self.tau, lattice=self.lattice,
                             nodes=nodes, graph=graph, reach=reach, time_offset=self.time_offset, elements=elements,
                             start_nodes=start_nodes, structure=structure, timings=dict(self.timings),
                             exact_above=self.exact_above)

    def reduction_may_cut(self, value: float | None) -> bool:
        """True when a walk better than ``value`` might use a node the reduced graph removed."""
        return value is None or value < self.exact_above

    @property
    def n(self) -> int:
        return int(self.nodes.size)

    @property
    def turns(self) -> tuple[int, ...]:
        """The kinematics: a fixed wing turns by these multiples of 60 degrees per step (:mod:`.kinematics`).

        Every solver, bound, oracle and check reads them here; :meth:`with_turns` gives the same problem
        under another rule (``solve`` does that once, for the rule the chosen formulation models)."""
        return self.structure.turns

    def with_turns(self, turns: tuple[int, ...]) -> SearchProblem:
        """The same problem under the turn rule ``turns`` (``self`` when unchanged; made once per rule)."""
        turns = tuple(int(t) for t in turns)
        if turns == self.turns:
            return self
        variants = self.__dict__.setdefault("_by_turns", {})     # a frozen dataclass: its cache lives in __dict__
        if turns not in variants:
            out = replace(self, structure=self.structure.with_turns(turns), timings=dict(self.timings))
            if "adjacency" in self.__dict__:      # geometry, not kinematics: the cached matrix stays valid
                out.__dict__["adjacency"] = self.__dict__["adjacency"]
            variants[turns] = out
        return variants[turns]

    @property
    def fixed_wing(self) -> bool:
        return self.scenario.platform.is_fixed_wing

    @cached_property
    def adjacency(self) -> sp.csr_matrix:
        """``A`` on model nodes (a rotary wing has ``a_vv = 1``: hover)."""
        return adjacency_matrix(self.graph, [int(v) for v in self.nodes])

    @property
    def xy(self) -> np.ndarray:
        return self.lattice.xy[self.nodes]

    def index_of(self, lattice_id: int) -> int:
        i = int(np.searchsorted(self.nodes, lattice_id))
        if i >= self.n or self.nodes[i] != lattice_id:
            raise KeyError(lattice_id)
        return i

    def describe(self) -> dict:
        return {
            "K": self.K, "platform": self.scenario.platform.kind, "start": self.start.describe(),
            "tau": self.tau, "lattice_nodes": self.lattice.num_nodes, "reduced_nodes": self.n,
            "elements": self.elements.num_elements, "time_offset": self.time_offset,
            "exact_above": self.exact_above,
        }


def build_problem(scenario: Scenario, K: int, start: Start | None = None, tau: float = DEFAULT_TAU,
                  dilated: bool = True, turns: tuple[int, ...] = FIXED_WING_TURNS) -> SearchProblem:
    """Build the K-step problem of one planning stage.

    ``tau`` is relative to the map's total mass; ``dilated=False`` is the paper's (lossy) reduction:
    nodes that see too little mass are dropped even where a walk needs them to connect two islands.
    ``turns`` is the fixed wing's turn rule (Fig. 1's -60/0/+60 degrees; ``PRINTED_14_TURNS`` adds the 180
    degrees the printed eq. (14) admits); it travels on the problem (:attr:`SearchProblem.turns`).

    >>> from uavsearch.scenario import scattered_instance
    >>> p = build_problem(scattered_instance(0), K=4)
    >>> p.K, p.n > 0, p.elements.num_elements > 0
    (4, True, True)
    """
    import time

    t0 = time.perf_counter()
    from .. import validate
    from ..scenario import Scenario
    from .kinematics import check_turns

    validate.instance("scenario", scenario, Scenario, "a Scenario")
    start = FreeStart() if start is None else start
    if isinstance(K, bool) or not isinstance(K, (int, np.integer)) or K < 1:
        raise InputError("K", K, "the lookahead must be an integer >= 1")
    K = int(K)
    if isinstance(tau, bool) or not validate._is_number(tau) or not (math.isfinite(tau) and tau >= 0):
        raise InputError("tau", tau, "the reduced-graph threshold must be a finite number >= 0")
    tau = float(tau)
    dilated = validate.boolean("dilated", dilated)
    turns = check_turns(turns)
    from .size import check_size

    check_size(scenario, K)
    plat = scenario.platform
    width, height = scenario.extent
    lattice = hex_lattice(width, height, plat.spacing)

    start_nodes: tuple[int, int] | None = None
    start_point: tuple[float, float] | None = None
    if isinstance(start, StartState):
        v0 = lattice.locate(start.x, start.y, field="start")
        prev = -1
        if plat.is_fixed_wing:
            dq, dr = DIRECTIONS[start.heading_index]
            prev = int(lattice.node_at(lattice.q[v0] - dq, lattice.r[v0] - dr))
            if prev < 0:
                raise InputError("start", (start.x, start.y, start.heading_deg),
                                 "the previous waypoint v_-1 behind this heading is off the lattice")
        start_nodes = (prev, v0)
    elif isinstance(start, Relocation):
        if not (-plat.spacing <= start.x <= width + plat.spacing and -plat.spacing <= start.y <= height + plat.spacing):
            raise InputError("start", (start.x, start.y),
                             f"lies outside the search area [0, {width:g}] x [0, {height:g}] and its lattice")
        start_point = (start.x, start.y)
    elif not isinstance(start, FreeStart):
        raise InputError("start", start, "must be FreeStart, Relocation or StartState")

    steps_all = relocation_steps(lattice.xy, start_point, plat.relocation_speed)
    reach_all, k_prime = reachability_matrix(steps_all, K)
    time_offset = k_prime - 1 if isinstance(start, Relocation) else 0

    cloud = scenario.particles
    if cloud is not None:     # particles: what each lattice node sees of them, exactly (no cells in between)
        seen_all = particle_elements(cloud, lattice.xy, scenario.sensor, K, time_offset, scenario.extent, merge=False)
        rewards = np.stack([seen_all.weights @ L for L in seen_all.location]) if seen_all.num_elements else \
            np.zeros((K, lattice.num_nodes))
    else:
        fov_all = fov_matrix(lattice.xy, scenario.shape, scenario.cell_size, scenario.sensor)
        maps = np.stack([scenario.map_at(time_offset + k) for k in range(1, K + 1)])
        rewards = node_rewards(fov_all, maps)
    mass = float(scenario.prior.sum())
    useful = None                  # (K, lattice nodes): the (step, node) pairs the exact reduction keeps
    if tau == 0:
        kept = np.arange(lattice.num_nodes)
    else:
        kept = reduced_node_set(rewards, tau * mass)
        if dilated and kept.size:
            # exact: every waypoint of a walk that sees mass >= tau somewhere is within |k - j| moves of where
            # (step j) it sees it, so only those (step, node) pairs are kept, and the nodes of any of them
            useful = dilate_in_time(lattice, rewards >= tau * mass)
            kept = np.flatnonzero(useful.any(axis=0))
    t1 = time.perf_counter()
    extra = [v for v in (start_nodes or ()) if v >= 0]
    nodes = np.unique(np.concatenate([kept, np.asarray(extra, dtype=np.int64)])).astype(np.int64)
    if nodes.size == 0:
        raise InputError("tau", tau, f"no lattice node sees probability mass >= tau within K={K} steps; lower tau")

    # k' is taken over the whole lattice (the platform may relocate anywhere), R on the model nodes.
    reach = reach_all[:, nodes]
    plain_reach = reach
    if useful is not None:
        reach = reach & useful[:, nodes]
    graph = platform_graph(lattice, nodes, rotary=not plat.is_fixed_wing)

    lookup = np.full(lattice.num_nodes + 1, -1, dtype=np.int64)  # last slot maps lattice -1 to -1
    lookup[nodes] = np.arange(nodes.size)
    nbr = lookup[lattice.neighbours()[nodes]]
    model_start = None
    struct_start = None
    if start_nodes is not None:
        prev, v0 = start_nodes
        model_start = (int(lookup[prev]) if prev >= 0 else -1, int(lookup[v0]))
        struct_start = (model_start[1], start.heading_index if plat.is_fixed_wing else 0)
    structure = WalkStructure(neighbours=nbr, reach=reach, fixed_wing=plat.is_fixed_wing, start=struct_start,
                              turns=turns)
    if not structure.has_walk and reach is not plain_reach:
        # no walk from this start sees mass >= tau: any walk is as good, so the pairs stay as reachability has them
        reach = plain_reach
        structure = replace(structure, reach=reach)
    if not structure.has_walk:
        raise InputError(
            "start", start.describe(),
            f"no feasible {K}-step walk exists in the reduced graph ({nodes.size} nodes at tau={tau:g}); "
            "start closer to the probability mass, relocate (--start X,Y) or lower tau",
        )
    t2 = time.perf_counter()
    if cloud is not None:
        elements = seen_all.on_nodes(nodes, merge=cloud.group)
    else:
        elements = build_elements(scenario.prior, scenario.drift, fov_all[:, nodes], K, time_offset)
    t3 = time.perf_counter()
    full = nodes.size == lattice.num_nodes
    return SearchProblem(
        scenario=scenario, K=K, start=start, tau=float(tau), lattice=lattice, nodes=nodes, graph=graph,
        reach=reach, time_offset=time_offset, elements=elements, start_nodes=model_start, structure=structure,
        timings={"graph_seconds": t1 - t0 + (t2 - t1), "elements_seconds": t3 - t2, "total_seconds": t3 - t0},
        exact_above=0.0 if full else (K * tau * mass if dilated else math.inf),
    )
