"""The paper's BILP, eqs. (9)-(18) of Sect. 3.6, as printed and corrected: one function per equation.

Variables: ``z_v[t, v]`` (platform at model node ``v`` at time ``t``) for the
planning steps ``t = 1..K``, preceded by ``t = -1, 0`` when the stage starts
from a known state (eq. 16), and ``z_e[e]`` (element ``e`` covered).

==========================  =======  ============================================================
function                    family   row
==========================  =======  ============================================================
:func:`coverage_10`         (10)     ``sum_k sum_v l^k_ev z_v^k - z_e >= 0``
:func:`one_node_11`         (11)     ``sum_v z_v^t <= 1``
:func:`walk_continues_12`   (12)     ``sum_v z_v^t - sum_v z_v^{t+1} <= 0``
:func:`adjacency_13`        (13)     ``sum_v' abar_vv' z_v'^{t+1} + z_v^t <= 1``, ``abar = 1 - A``
:func:`adjacency_13_sparse` (13')    ``z_v^t - sum_v' a_vv' z_v'^{t+1} <= 0`` (``paper-reduced``)
:func:`kinematics_14`       (14)     ``sum_v' a_vv' z_v'^{t+1} + z_v^{t-1} <= 1`` (fixed wing)
:func:`relocation_15`       (15)     ``sum_{v,k} rbar_vk z_v^k = 0``
:func:`connecting_16`       (16)     ``z_{v0}^0 = 1, z_{v-1}^{-1} = 1``
:func:`two_waypoints_17`    (17)     ``sum_{v, k>=1} z_v^k >= 2`` (``K >= 2``)
==========================  =======  ============================================================

(18), every variable binary, is the spec's integrality.  A rotary wing
(``psi = 1``) has ``a_vv = 1``, so it may hover, and its (14) is implied by (11)
and left out.

``paper-reduced`` is the corrected model made smaller without changing its
integer solutions: (13') in place of (13) (equivalent given (11)-(12)),
(node, time) pairs no feasible walk can occupy removed (forward/backward
reachability), and elements with identical cover sets merged into one with the
summed reward.

Paper trap: with ``a_vv = 0`` the printed (14) does not forbid
``v -> w -> v``: for ``v = v_{k-1}`` the left side is ``0 + 1``.  The printed
rows admit the turns -60, 0, +60 and 180 degrees.  The corrected formulation
uses the closed neighbourhood ``A + I`` in (14), which forbids the back-flight
and leaves exactly the three turns of Fig. 1.  See docs/decisions.md.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from ..problem.problem import SearchProblem
from .algebra import Rows, equation
from .spec import BILPSpec, ConstraintFamily, VariableBlock, inf_array
from ..problem.elements import merge_identical_rows

SECTION = "Sect. 3.6"


def paper_times(problem: SearchProblem) -> list[int]:
    """Time indices of the ``z_v`` block: ``[-1, 0,] 1..K``."""
    pre: list[int] = []
    if problem.start_nodes is not None:
        pre = ([-1] if problem.fixed_wing else []) + [0]
    return pre + list(range(1, problem.K + 1))


@dataclass(frozen=True, eq=False)
class PaperModel:
    """The index sets of one paper model: times ``T``, nodes ``V``, which ``(t, v)`` slots have a
    variable, and the elements.  Every equation function reads its sets from here."""

    problem: SearchProblem
    times: list[int]
    keep: np.ndarray                  # (|T|, n) bool: slot (t, v) has a variable z_v^t
    C: sp.csr_matrix                  # coverage l^k_ev over the kept slots (rows: elements, merged if reduced)
    weights: np.ndarray               # w_e
    group: np.ndarray                 # original element -> row of C

    @property
    def n(self) -> int:
        return self.problem.n

    @cached_property
    def keep_cols(self) -> np.ndarray:
        return np.flatnonzero(self.keep.ravel())

    @property
    def nz(self) -> int:
        return int(self.keep_cols.size)

    @property
    def E(self) -> int:
        return int(self.weights.size)

    @property
    def nvar(self) -> int:
        return self.nz + self.E

    @property
    def first(self) -> int:
        """Position of ``t = 1`` in ``times``."""
        return self.times.index(1)

    @cached_property
    def slot_t(self) -> np.ndarray:
        return np.repeat(np.arange(len(self.times)), self.n)[self.keep_cols]

    @cached_property
    def slot_v(self) -> np.ndarray:
        return np.tile(np.arange(self.n), len(self.times))[self.keep_cols]

    @property
    def pairs(self) -> list[int]:
        """Times ``t`` with ``t + 1`` in ``T`` that (12)-(13) link (from ``t = 0`` with a start state)."""
        t0 = 0 if self.problem.start_nodes is not None else 1
        return [t for t in self.times if t >= t0 and t + 1 in self.times]

    @property
    def mids(self) -> list[int]:
        """Times ``t`` with ``t - 1`` and ``t + 1`` in ``T`` that (14) links."""
        return [t for t in self.times if t - 1 in self.times and t + 1 in self.times]

    def select(self, wanted: list[int]) -> sp.csr_matrix:
        """``(len(wanted), |T|)`` 0/1 matrix picking each wanted time."""
        pos = {t: i for i, t in enumerate(self.times)}
        cols = np.array([pos[t] for t in wanted], dtype=np.int64)
        return sp.csr_matrix((np.ones(cols.size), (np.arange(cols.size), cols)), shape=(cols.size, len(self.times)))

    def on_z(self, M: sp.spmatrix) -> sp.csr_matrix:
        """Rows written over the full ``z_v`` grid (time-major), restricted to the kept columns, plus ``z_e``."""
        M = sp.csr_matrix(M)[:, self.keep_cols]
        return sp.hstack([M, sp.csr_matrix((M.shape[0], self.E))], format="csr")

    def labels(self, eq: str, ts: list[int]) -> tuple[str, ...]:
        """``eq[t=.., v=..]`` for rows laid out time-major over the model nodes."""
        return tuple(f"{eq}[t={t},v={int(v)}]" for t in ts for v in self.problem.nodes)

    @property
    def adjacency(self) -> sp.csr_matrix:
        """``A`` over the model nodes (hover loops ``a_vv = 1`` only for a rotary wing)."""
        return self.problem.adjacency.astype(np.float64).tocsr()


# -- the equations ------------------------------------------------------------------------------------------

@equation("coverage", "(10)", r"z_e \leq \sum_{k=1}^{K} \sum_{v \in V} l^k_{ev}\, z_v^k", r"e \in E", SECTION)
def coverage_10(m: PaperModel) -> Rows:
    """(10) ``sum_{k=1..K} sum_{v in V} l^k_{e,v} z_v^k - z_e >= 0`` for all ``e in E``.

    An element counts only if some waypoint sees it (MAX-K-COVERAGE: once, however often seen).
    """
    A = sp.hstack([m.C, -sp.identity(m.E, format="csr")], format="csr")
    return Rows(A, np.zeros(m.E), inf_array(m.E), tuple(f"(10)[e={e}]" for e in range(m.E)),
                "an element counts only if some waypoint sees it")


@equation("one_node_per_step", "(11)", r"\sum_{v \in V} z_v^t \leq 1", r"t \in T", SECTION)
def one_node_11(m: PaperModel) -> Rows:
    """(11) ``sum_{v in V} z_v^t <= 1`` for all ``t in T``: at most one waypoint per time."""
    T = len(m.times)
    M = sp.kron(sp.identity(T), sp.csr_matrix(np.ones((1, m.n))), format="csr")
    return Rows(m.on_z(M), inf_array(T, -1), np.ones(T), tuple(f"(11)[t={t}]" for t in m.times),
                "at most one waypoint per time")


@equation("walk_continues", "(12)", r"\sum_{v \in V} z_v^t - \sum_{v \in V} z_v^{t+1} \leq 0", r"t, t+1 \in T", SECTION)
def walk_continues_12(m: PaperModel) -> Rows:
    """(12) ``sum_v z_v^t - sum_v z_v^{t+1} <= 0`` for ``t = 1..K-1`` (and ``t = 0`` with a start state).

    The walk may begin late (relocation), but once begun it has a waypoint at every later time.
    """
    D = m.select(m.pairs) - m.select([t + 1 for t in m.pairs])
    M = sp.kron(D, sp.csr_matrix(np.ones((1, m.n))), format="csr")
    k = len(m.pairs)
    return Rows(m.on_z(M), inf_array(k, -1), np.zeros(k), tuple(f"(12)[t={t}]" for t in m.pairs),
                "no gap once the walk has begun")


@equation("adjacency", "(13)", r"z_v^t + \sum_{v' \in V} \bar a_{vv'}\, z_{v'}^{t+1} \leq 1",
          r"v \in V,\ t, t+1 \in T", SECTION)
def adjacency_13(m: PaperModel) -> Rows:
    """(13) ``sum_{v'} abar_{v,v'} z_{v'}^{t+1} + z_v^t <= 1`` for all ``v``, ``t``, with ``abar = 1 - A``.

    If the platform is at ``v`` at ``t``, every non-neighbour of ``v`` is excluded at ``t + 1``.
    The rows are dense (``|V|`` terms each): the cause of HiGHS's long presolve (docs/solvers.md).
    """
    Abar = sp.csr_matrix(1.0 - m.adjacency.toarray())
    Abar.eliminate_zeros()
    I_n = sp.identity(m.n, format="csr")
    M = sp.kron(m.select(m.pairs), I_n) + sp.kron(m.select([t + 1 for t in m.pairs]), Abar)
    r = len(m.pairs) * m.n
    return Rows(m.on_z(M), inf_array(r, -1), np.ones(r), m.labels("(13)", m.pairs),
                "z_v^t and a non-neighbour at t+1 exclude each other")


@equation("adjacency", "(13')", r"z_v^t \leq \sum_{v' \in V} a_{vv'}\, z_{v'}^{t+1}", r"v \in V,\ t, t+1 \in T", SECTION)
def adjacency_13_sparse(m: PaperModel) -> Rows:
    """(13') ``z_v^t - sum_{v'} a_{v,v'} z_{v'}^{t+1} <= 0`` for all ``v``, ``t``: the sparse (13).

    Equivalent to (13) given (11)-(12) (a waypoint at ``t`` forces one at ``t + 1``, and that one must be
    a neighbour); ``a_vv = 1`` is a rotary wing's hover.
    """
    I_n = sp.identity(m.n, format="csr")
    M = sp.kron(m.select(m.pairs), I_n) - sp.kron(m.select([t + 1 for t in m.pairs]), m.adjacency)
    r = len(m.pairs) * m.n
    return Rows(m.on_z(M), inf_array(r, -1), np.zeros(r), m.labels("(13')", m.pairs),
                "z_v^t <= sum of its neighbours at t+1 (sparse (13))")


@equation("kinematics", "(14)", r"z_v^{t-1} + \sum_{v' \in N[v]} z_{v'}^{t+1} \leq 1",
          r"v \in V,\ t-1, t+1 \in T", SECTION + " (corrected: closed neighbourhood)")
def kinematics_14(m: PaperModel) -> Rows | None:
    """(14), corrected: ``sum_{v' in N[v]} z_{v'}^{t+1} + z_v^{t-1} <= 1`` for all ``v``, ``t``, fixed wing.

    ``N[v] = N(v) + {v}`` (the matrix ``A + I``): two steps after ``v`` the platform is neither back at
    ``v`` nor next to it, i.e. no sharp turn and no back-flight ``v -> w -> v``; exactly the turns of
    Fig. 1.  A rotary wing (``psi = 1``) has none: the row is implied by (11).
    """
    return _kinematics(m, m.adjacency + sp.identity(m.n, format="csr"),
                       "no sharp turn and no back-flight (closed neighbourhood)")


@equation("kinematics", "(14)", r"z_v^{t-1} + \sum_{v' \in V} a_{vv'}\, z_{v'}^{t+1} \leq 1",
          r"v \in V,\ t-1, t+1 \in T", SECTION + " (as printed)")
def kinematics_14_printed(m: PaperModel) -> Rows | None:
    """(14) as printed: ``sum_{v'} a_{v,v'} z_{v'}^{t+1} + z_v^{t-1} <= 1 + psi`` with ``psi = 0``.

    With ``a_vv = 0`` it does not forbid ``v -> w -> v`` (the left side is ``0 + 1``): the printed rows
    admit the turns -60, 0, +60 and 180 degrees (the paper trap of docs/decisions.md).
    """
    return _kinematics(m, m.adjacency, "no sharp turn (as printed: a_vv = 0 admits v -> w -> v)")


def _kinematics(m: PaperModel, N: sp.spmatrix, description: str) -> Rows | None:
    if not m.problem.fixed_wing:
        return None
    I_n = sp.identity(m.n, format="csr")
    M = sp.kron(m.select([t - 1 for t in m.mids]), I_n) + sp.kron(m.select([t + 1 for t in m.mids]), N)
    r = len(m.mids) * m.n
    return Rows(m.on_z(M), inf_array(r, -1), np.ones(r), m.labels("(14)", m.mids), description)


@equation("relocation", "(15)", r"\sum_{k=1}^{K} \sum_{v \in V} \bar r_{vk}\, z_v^k = 0", "", SECTION)
def relocation_15(m: PaperModel) -> Rows | None:
    """(15) ``sum_{v in V} sum_{k=1..K} z_v^k rbar_{v,k} = 0`` with ``rbar = 1 - R`` (eq. 8).

    No waypoint before the node can be reached from the relocation point; left out when every node is
    reachable at every step (a free start).
    """
    reach = m.problem.reach
    rbar = np.concatenate([np.zeros(m.first * m.n, dtype=bool), ~reach.ravel()])[m.keep_cols]
    if not rbar.any():
        return None
    row = sp.csr_matrix(np.concatenate([rbar.astype(float), np.zeros(m.E)])[None, :])
    return Rows(row, np.zeros(1), np.zeros(1), ("(15)",), "no waypoint before the node can be reached at s_reloc")


@equation("connecting", "(16)", r"z_{v_0}^0 = 1,\quad z_{v_{-1}}^{-1} = 1", "", SECTION)
def connecting_16(m: PaperModel) -> Rows | None:
    """(16) ``z_{v_0}^0 = 1, z_{v_-1}^{-1} = 1``: the stage continues from the last two waypoints.

    With (12)-(14) at ``t = -1, 0`` they make the first new waypoint a legal move from ``v_-1 -> v_0``.
    A rotary wing fixes ``v_0`` only.
    """
    p = m.problem
    if p.start_nodes is None:
        return None
    prev, v0 = p.start_nodes
    full = [m.times.index(0) * m.n + v0] + ([m.times.index(-1) * m.n + prev] if p.fixed_wing else [])
    pos = np.searchsorted(m.keep_cols, full)
    A = sp.csr_matrix((np.ones(len(full)), (np.arange(len(full)), pos)), shape=(len(full), m.nvar))
    return Rows(A, np.ones(len(full)), np.ones(len(full)), ("(16)[v_0]", "(16)[v_-1]")[:len(full)],
                "the stage continues from v_-1, v_0")


@equation("two_waypoints", "(17)", r"\sum_{k=1}^{K} \sum_{v \in V} z_v^k \geq 2", "", SECTION)
def two_waypoints_17(m: PaperModel) -> Rows | None:
    """(17) ``sum_{v in V} sum_{k=1..K} z_v^k >= 2`` (for ``K >= 2``): two waypoints to connect the next stage.

    The walk rule it states is :func:`uavsearch.problem.kinematics.latest_start`.
    """
    if m.problem.K < 2:
        return None
    row = sp.csr_matrix(np.concatenate([(m.slot_t >= m.first).astype(float), np.zeros(m.E)])[None, :])
    return Rows(row, np.full(1, 2.0), inf_array(1), ("(17)",), "leave two waypoints to connect the next stage")


# -- the model ----------------------------------------------------------------------------------------------

def paper_model(problem: SearchProblem, reduced: bool = False, keep_nodes: np.ndarray | None = None) -> PaperModel:
    """The index sets: every ``(t, v)`` slot, or (``reduced``) only those on some feasible walk, elements merged."""
    times = paper_times(problem)
    n = problem.n
    first = times.index(1)
    keep = np.ones((len(times), n), dtype=bool)
    if reduced:
        keep[first:] = problem.structure.alive_nodes()
        if keep_nodes is not None:
            keep[first:] &= keep_nodes
    keep_cols = np.flatnonzero(keep.ravel())
    C = sp.hstack([sp.csr_matrix((problem.elements.num_elements, first * n)), problem.elements.coverage],
                  format="csr")[:, keep_cols]
    weights = problem.elements.weights
    group = np.arange(weights.size)
    if reduced:
        C, weights, group = merge_identical_rows(C, weights)
    return PaperModel(problem, times, keep, C.tocsr(), weights, group)


def build_paper(problem: SearchProblem, corrected: bool = True, reduced: bool = False,
                keep_nodes: np.ndarray | None = None, name: str | None = None) -> BILPSpec:
    """Eqs. (9)-(18); ``corrected=False`` keeps the printed (14); ``reduced`` gives ``paper-reduced``;
    ``keep_nodes`` (``(K, n)`` bool, with ``reduced``) removes further (node, step) pairs (state fixing)."""
    m = paper_model(problem, reduced, keep_nodes)
    kinematics = kinematics_14 if corrected else kinematics_14_printed
    adjacency = adjacency_13_sparse if reduced else adjacency_13
    equations = (coverage_10, one_node_11, walk_continues_12, adjacency, kinematics, relocation_15,
                 connecting_16, two_waypoints_17)
    fams = [f for f in (eq(m) for eq in equations) if f is not None]
    notes = [] if problem.fixed_wing else ["(14) omitted: with psi = 1 (rotary wing) it is implied by (11)"]
    if reduced:
        fams = [_drop_empty_rows(f) for f in fams]
        full = len(m.times) * m.n
        notes.append(f"{problem.elements.num_elements} elements merged into {m.E}; "
                     f"{full - m.nz} of {full} (node, time) pairs pruned")
    return BILPSpec(
        name=problem.scenario.name, formulation=name or ("paper-reduced" if reduced else
                                                         ("paper-corrected" if corrected else "paper")),
        blocks=_blocks(m, reduced), families=tuple(fams), objective=np.concatenate([np.zeros(m.nz), m.weights]),
        col_lower=np.zeros(m.nvar), col_upper=np.ones(m.nvar), integrality=np.ones(m.nvar, dtype=bool),
        decode_path=lambda x: _decode(m, x), encode_walk=lambda steps, nodes: _encode(m, steps, nodes),
        problem=problem, notes=tuple(notes), meta={"element_group": m.group, "occupancy": _occupancy(m)},
    )


def _occupancy(m: PaperModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(k, model node, column)`` of every variable that says "the platform is at this node at planning step k"."""
    on = np.flatnonzero(m.slot_t >= m.first)
    return np.asarray(m.times)[m.slot_t[on]], m.slot_v[on], on


def _blocks(m: PaperModel, reduced: bool) -> tuple[VariableBlock, VariableBlock]:
    if reduced:
        labels = np.array([f"t={m.times[t]},v={m.problem.nodes[v]}" for t, v in zip(m.slot_t, m.slot_v)])
        zv = VariableBlock("z_v", 0, (m.nz,), (labels,), "platform at node v at time t")
    else:
        zv = VariableBlock("z_v", 0, (len(m.times), m.n), (np.array(m.times), m.problem.nodes),
                           "platform at node v at time t", axes=("t", "v"))
    return zv, VariableBlock("z_e", m.nz, (m.E,), (np.arange(m.E),),
                             "element e covered" + (" (merged elements)" if reduced else ""), axes=("e",))


def _decode(m: PaperModel, x: np.ndarray) -> tuple[list[int], list[int]]:
    on = np.flatnonzero(x[:m.nz] > 0.5)
    on = on[m.slot_t[on] >= m.first]
    on = on[np.argsort(m.slot_t[on], kind="stable")]
    return [int(m.times[m.slot_t[j]]) for j in on], [int(m.slot_v[j]) for j in on]


def _encode(m: PaperModel, steps: list[int], nodes: list[int]) -> np.ndarray:
    p, n = m.problem, m.n
    x = np.zeros(m.nvar)
    hits = [(m.first + k - 1) * n + i for k, i in zip(steps, nodes)]
    if p.start_nodes is not None:
        prev, v0 = p.start_nodes
        hits.append(m.times.index(0) * n + v0)
        if p.fixed_wing:
            hits.append(m.times.index(-1) * n + prev)
    col_of = np.full(len(m.times) * n, -1, dtype=np.int64)
    col_of[m.keep_cols] = np.arange(m.nz)
    cols = col_of[hits]
    if (cols < 0).any():
        raise ValueError("the walk uses a (node, time) pair the reduced model pruned")
    x[cols] = 1.0
    x[m.nz:] = (m.C @ x[:m.nz] > 0.5).astype(float)
    return x


def _drop_empty_rows(f: ConstraintFamily) -> ConstraintFamily:
    keep = np.diff(f.A.indptr) > 0
    if keep.all():
        return f
    labels = None if f.row_labels is None else tuple(lab for lab, k in zip(f.row_labels, keep) if k)
    return replace(f, A=f.A[keep], lower=f.lower[keep], upper=f.upper[keep], row_labels=labels)
