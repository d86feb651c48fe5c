"""Flow formulations on the time-expanded line graph (the tighter formulations of the design).

Variables:

* ``y[k, s]`` binary: the platform is in state ``s`` at step ``k``; a fixed-wing
  state is (node, heading of the last step) or (node, no heading) at a walk's
  first waypoint, a rotary-wing state is the node.  Only (state, step) pairs on
  some complete feasible walk get a variable (forward/backward pruning, (c)).
* ``f[k, s, s']`` continuous: a move between consecutive steps; ``b[k, s]``
  continuous: the walk begins in ``s`` at ``k`` (free start / relocation), or
  leaves the start state towards ``s`` (start state).
* ``z_e`` continuous in [0, 1]: element covered (merged elements, (b)).

Rows: ``flow_in`` (``y`` = moves in + begin), ``flow_out`` (``y`` = moves out, before
``K``), ``one_walk`` (the begin variables sum to 1), and coverage.  Kinematics
are plain flow: the line graph's arcs are the allowed turns.  ``f``, ``b`` and
``z_e`` are integral whenever ``y`` is (``implied_integer``).

Coverage, two ways:

* ``flow`` counts *entries* (strengthening (d)): the move ``(k, v) -> (k+1, v')``
  credits only the elements ``v'`` sees at ``k+1`` that ``v`` did not see at
  ``k``; the first waypoint credits all it sees.  Valid because a covered element
  is entered at least once; tighter because a walk that lingers over an element
  is credited once per visit in the paper's row (10).  It is the LP counterpart
  of the native solver's pairwise bound.
* ``flow-occupancy`` counts every visit, like row (10) of the paper.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..problem.kinematics import NO_HEADING, WalkStructure
from ..problem.problem import SearchProblem
from .algebra import Rows, equation
from .spec import BILPSpec, VariableBlock, inf_array
from ..problem.elements import merge_identical_rows


@dataclass(frozen=True, eq=False)
class FlowNetwork:
    """The index sets of a flow model: the kept (state, step) pairs ``y``, the moves ``f`` between them
    (``f_src -> f_dst``), the begin variables ``b`` (on states ``b_y``) and ``E`` merged elements.
    Columns are laid out ``[y | f | b | z_e]``."""

    K: int
    ny: int
    nf: int
    nb: int
    E: int
    y_step: np.ndarray        # 0-based step of each y
    f_src: np.ndarray         # y index a move leaves
    f_dst: np.ndarray         # y index a move enters
    b_y: np.ndarray           # y index a begin variable starts
    state_text: tuple[str, ...]

    @property
    def nvar(self) -> int:
        return self.ny + self.nf + self.nb + self.E

    @property
    def of(self) -> int:
        return self.ny

    @property
    def ob(self) -> int:
        return self.ny + self.nf

    @property
    def oz(self) -> int:
        return self.ny + self.nf + self.nb

    def rows(self, r, c, v, nrows: int) -> sp.csr_matrix:
        return sp.csr_matrix((v, (r, c)), shape=(nrows, self.nvar))


@equation("flow_in", "flow", r"y^k_{s'} = \sum_{s \to s'} f^{k-1}_{ss'} + b^k_{s'}", r"s' \in S,\ k = 1..K",
          "line graph of Sect. 3.1 (Definition 3.3), time-expanded")
def flow_in(net: FlowNetwork) -> Rows:
    """``y^k_{s'} - sum_{s -> s'} f^{k-1}_{s,s'} - b^k_{s'} = 0``: a state is entered by a move or by the walk's
    beginning.  With :func:`flow_out` it is the walk structure of (11)-(14): the arcs ``s -> s'`` of the
    line graph are exactly the allowed turns, so no kinematics row is needed."""
    ny, nf, nb = net.ny, net.nf, net.nb
    r = np.concatenate([np.arange(ny), net.f_dst, net.b_y])
    c = np.concatenate([np.arange(ny), net.of + np.arange(nf), net.ob + np.arange(nb)])
    v = np.concatenate([np.ones(ny), -np.ones(nf), -np.ones(nb)])
    return Rows(net.rows(r, c, v, ny), np.zeros(ny), np.zeros(ny), tuple(f"(flow_in)[{t}]" for t in net.state_text),
                "a state is entered by a move or by the walk's beginning")


@equation("flow_out", "flow", r"y^k_s = \sum_{s \to s'} f^k_{ss'}", r"s \in S,\ k = 1..K-1",
          "eq. (12) as flow conservation")
def flow_out(net: FlowNetwork) -> Rows:
    """``y^k_s - sum_{s -> s'} f^k_{s,s'} = 0`` for ``k < K``: the walk goes on until step ``K`` (eq. 12)."""
    before = np.flatnonzero(net.y_step < net.K - 1)
    pos = np.full(net.ny, -1)
    pos[before] = np.arange(before.size)
    r = np.concatenate([pos[before], pos[net.f_src]])
    c = np.concatenate([before, net.of + np.arange(net.nf)])
    v = np.concatenate([np.ones(before.size), -np.ones(net.nf)])
    return Rows(net.rows(r, c, v, before.size), np.zeros(before.size), np.zeros(before.size),
                tuple(f"(flow_out)[{net.state_text[i]}]" for i in before), "the walk goes on until step K (eq. 12)")


@equation("one_walk", "(16)-(17)", r"\sum_{s,k} b^k_s = 1", "", "eqs. (16)-(17): one walk, from the start state if any")
def one_walk(net: FlowNetwork) -> Rows:
    """``sum_{s,k} b^k_s = 1``: exactly one walk begins, from the start state (16) if there is one, and no later
    than the latest start of (17)."""
    A = net.rows(np.zeros(net.nb, np.int64), net.ob + np.arange(net.nb), np.ones(net.nb), 1)
    return Rows(A, np.ones(1), np.ones(1), ("(one_walk)",), "exactly one walk begins (from the start state, if any)")


@equation("coverage", "(10')", r"z_e \leq \sum_{(s,s',k)} [e \in \mathrm{FOV}_{k+1}(v') \setminus \mathrm{FOV}_k(v)]\, "
          r"f^k_{ss'} + \sum_{s,k} [e \in \mathrm{FOV}_k(v)]\, b^k_s", r"e \in E", "eq. (10) strengthened: entries")
def coverage_entries(net: FlowNetwork, C: sp.csr_matrix) -> Rows:
    """(10') ``z_e <= sum of the moves and begins that enter e's FOV``: covered only if some move enters it.

    Valid because a covered element is entered at least once; tighter than (10) because a walk that lingers
    over an element is credited once per visit there."""
    return _coverage(net, C, "(10')", "covered only if some move enters its FOV")


@equation("coverage", "(10)", r"z_e \leq \sum_{k=1}^{K} \sum_{s \ni v} l^k_{ev}\, y^k_s", r"e \in E", "eq. (10) on states")
def coverage_visits(net: FlowNetwork, C: sp.csr_matrix) -> Rows:
    """(10) on states: ``z_e <= sum_{k,s} l^k_{e,v(s)} y^k_s``: covered only if some waypoint sees it."""
    return _coverage(net, C, "(10)", "covered only if some waypoint sees it")


def _coverage(net: FlowNetwork, C: sp.csr_matrix, eq: str, description: str) -> Rows:
    A = sp.hstack([C, -sp.identity(net.E, format="csr")], format="csr")
    return Rows(A, np.zeros(net.E), inf_array(net.E), tuple(f"{eq}[e={e}]" for e in range(net.E)), description)


def build_flow(problem: SearchProblem, entry_coverage: bool = True, keep: np.ndarray | None = None,
               name: str | None = None) -> BILPSpec:
    """The flow model under the problem's turn rule; ``keep`` (``(K, num_states)`` bool) removes further
    (state, step) pairs (state fixing)."""
    S = problem.structure
    K, n, Hs = problem.K, problem.n, S.headings_per_node
    alive = S.alive                                   # (K, num_states)
    if keep is not None:
        alive = alive & keep.reshape(alive.shape)
    T = S.transitions.tocoo()
    ny = int(alive.sum())
    y_of = np.full(alive.shape, -1, dtype=np.int64)
    y_of[alive] = np.arange(ny)
    y_step, y_state = np.nonzero(alive)               # step index 0..K-1 (= step k-1)
    y_node = y_state // Hs

    # moves between steps k and k+1 (0-based k = 0..K-2)
    f_step, f_src, f_dst = [], [], []
    for k in range(K - 1):
        ok = alive[k, T.row] & alive[k + 1, T.col]
        f_step.append(np.full(ok.sum(), k))
        f_src.append(y_of[k, T.row[ok]])
        f_dst.append(y_of[k + 1, T.col[ok]])
    f_step = np.concatenate(f_step) if f_step else np.empty(0, np.int64)
    f_src = np.concatenate(f_src) if f_src else np.empty(0, np.int64)
    f_dst = np.concatenate(f_dst) if f_dst else np.empty(0, np.int64)
    nf = f_src.size

    # begin variables: one per state a walk can begin in at step 1 (start state) or any step (free)
    if problem.start_nodes is not None:
        v0, h0 = S.start
        s0 = S.state(v0, h0 if S.fixed_wing else 0)
        targets = T.col[T.row == s0]
        b_y = y_of[0, targets]
        b_y = b_y[b_y >= 0]
    else:
        first_slot = NO_HEADING if S.fixed_wing else 0
        is_start = (y_state % Hs) == first_slot if S.fixed_wing else np.ones(ny, dtype=bool)
        b_y = np.flatnonzero(is_start & (y_step <= S.latest_start - 1))
    nb = b_y.size

    # -- coverage: one column per "entry" (moves and begins), or per visit (y) -----------------------------
    L = problem.elements.coverage.tocsc()
    E0 = problem.elements.num_elements
    if entry_coverage:
        Cf = _columns(L, n, y_step[f_dst], y_node[f_dst])
        if nf:
            prev = _columns(L, n, y_step[f_src], y_node[f_src])
            Cf = (Cf - Cf.multiply(prev)).tocsc()
            Cf.eliminate_zeros()
        Cb = _columns(L, n, y_step[b_y], y_node[b_y])
        C = sp.hstack([sp.csc_matrix((E0, ny)), Cf, Cb], format="csr")
    else:
        Cy = _columns(L, n, y_step, y_node)
        C = sp.hstack([Cy, sp.csc_matrix((E0, nf + nb))], format="csr")
    C, weights, group = merge_identical_rows(C, problem.elements.weights)
    E = weights.size
    nvar = ny + nf + nb + E
    oy, of, ob, oz = 0, ny, ny + nf, ny + nf + nb

    head_of = (y_state % Hs) if S.fixed_wing else np.zeros(ny, dtype=np.int64)
    state_text = tuple(f"k={k + 1},v={problem.nodes[v]}" + (f",h={_heading_text(h, True)}" if S.fixed_wing else "")
                       for k, v, h in zip(y_step, y_node, head_of))
    y_labels = np.array(state_text)
    net = FlowNetwork(K, ny, nf, nb, E, y_step, f_src, f_dst, b_y, state_text)
    coverage = coverage_entries if entry_coverage else coverage_visits
    fams = [flow_in(net), flow_out(net), one_walk(net), coverage(net, C)]

    c = np.zeros(nvar)
    c[oz:] = weights
    integ = np.zeros(nvar, dtype=bool)
    integ[:ny] = True
    implied = ~integ
    blocks = (
        VariableBlock("y", oy, (ny,), (y_labels,), "in state (node, heading) at step k"),
        VariableBlock("f", of, (nf,), (np.array([f"{state_text[a]}->{_after_k(state_text[b])}" for a, b in zip(f_src, f_dst)]),),
                      "move between consecutive steps", binary=False),
        VariableBlock("b", ob, (nb,), (y_labels[b_y],), "the walk begins in this state", binary=False),
        VariableBlock("z_e", oz, (E,), (np.arange(E),), "element covered (merged elements)", binary=False, axes=("e",)),
    )
    arc_of = {(int(a), int(b)): j for j, (a, b) in enumerate(zip(f_src, f_dst))}
    begin_of = {int(yy): j for j, yy in enumerate(b_y)}

    def decode(x: np.ndarray) -> tuple[list[int], list[int]]:
        on = np.flatnonzero(x[:ny] > 0.5)
        on = on[np.argsort(y_step[on], kind="stable")]
        return [int(y_step[j]) + 1 for j in on], [int(y_node[j]) for j in on]

    def encode(steps: list[int], nodes: list[int]) -> np.ndarray:
        x = np.zeros(nvar)
        states = _walk_states(S, problem, steps, nodes)
        ys = [int(y_of[k - 1, s]) for k, s in zip(steps, states)]
        if min(ys) < 0:
            raise ValueError("the walk uses a pruned (state, step) pair")
        x[ys] = 1.0
        x[ob + begin_of[ys[0]]] = 1.0
        for a, b in zip(ys, ys[1:]):
            x[of + arc_of[(a, b)]] = 1.0
        x[oz:] = (C[:, : ny + nf + nb] @ x[: ny + nf + nb] > 0.5).astype(float)
        return x

    name = name or ("flow" if entry_coverage else "flow-occupancy")
    notes = (f"{E0} elements merged into {E}; {ny} of {K * S.num_states} (state, step) pairs kept",)
    return BILPSpec(
        name=problem.scenario.name, formulation=name, blocks=blocks, families=tuple(fams), objective=c,
        col_lower=np.zeros(nvar), col_upper=np.ones(nvar), integrality=integ, implied_integer=implied,
        decode_path=decode, encode_walk=encode, problem=problem, notes=notes,
        # Flow LPs are highly degenerate: HiGHS's dual simplex stalls on them (dense-0, K=6: no root LP in
        # 60 s) while its interior-point solver takes 3.5 s, so backends that can choose should use IPM.
        meta={"element_group": group, "degenerate_lp": True, "occupancy": (y_step + 1, y_node, np.arange(ny))},
    )


def _after_k(text: str) -> str:
    """``k=2,v=17,h=60deg`` -> ``v=17,h=60deg`` (the step of a move's head is implied)."""
    return text.split(",", 1)[1]


def _heading_text(h: int, fixed_wing: bool) -> str:
    if not fixed_wing:
        return "-"
    return "none" if h == NO_HEADING else f"{60 * h}deg"


def _columns(Ccsc: sp.csc_matrix, n: int, steps0: np.ndarray, nodes: np.ndarray) -> sp.csc_matrix:
    """Columns ``L^{k}[:, v]`` for each (step index, node) pair: one column selection of ``[L^1 ... L^K]``."""
    return Ccsc[:, steps0 * n + nodes]


def _walk_states(S: WalkStructure, problem, steps: list[int], nodes: list[int]) -> list[int]:
    """The state index of each waypoint of a walk."""
    if not S.fixed_wing:
        return list(nodes)
    out = []
    prev = problem.start_nodes[1] if problem.start_nodes is not None else None
    for v in nodes:
        h = NO_HEADING if prev is None else S.step_heading(prev, v)
        out.append(S.state(v, h))
        prev = v
    return out
