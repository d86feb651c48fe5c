"""The paper's BILP, eqs. (9)-(18), as printed and corrected.

Variables: ``z_v[t, v]`` (platform at model node ``v`` at time ``t``) for the
planning steps ``t = 1..K``, preceded by ``t = -1, 0`` when the stage starts
from a known state (eq. 16), and ``z_e[e]`` (element ``e`` covered).

Rows, named after the equations:

* (10) ``coverage``: ``sum_k sum_v l^k_ev z_v^k - z_e >= 0``;
* (11) ``one_node_per_step``: ``sum_v z_v^t <= 1``;
* (12) ``walk_continues``: ``sum_v z_v^t - sum_v z_v^{t+1} <= 0``;
* (13) ``adjacency``: ``sum_v' abar_vv' z_v'^{t+1} + z_v^t <= 1`` with
  ``abar = 1 - A`` (a rotary wing has ``a_vv = 1``, so it may hover);
* (14) ``kinematics`` (fixed wing, ``psi = 0``):
  ``sum_v' a_vv' z_v'^{t+1} + z_v^{t-1} <= 1``.  For a rotary wing
  (``psi = 1``) the row is implied by (11) and is left out;
* (15) ``relocation``: ``sum_{v,k} rbar_vk z_v^k = 0`` (only when some node is
  out of reach);
* (16) ``connecting``: ``z_{v0}^0 = 1, z_{v-1}^{-1} = 1``;
* (17) ``two_waypoints``: ``sum_{v, k>=1} z_v^k >= 2`` (for ``K >= 2``);
* (18): every variable binary.

``paper-reduced`` is the corrected model made smaller without changing its
integer solutions: (13) as the sparse ``z_v^t <= sum_{v' in N(v)} z_v'^{t+1}``
(equivalent given (11)-(12)), (node, time) pairs no feasible walk can occupy
removed (forward/backward reachability), and elements with identical cover
sets merged into one with the summed reward.

Paper trap: with ``a_vv = 0`` the printed (14) does not forbid
``v -> w -> v``: for ``v = v_{k-1}`` the left side is ``0 + 1``.  The printed
rows admit the turns -60, 0, +60 and 180 degrees.  The corrected formulation
uses the closed neighbourhood ``A + I`` in (14), which forbids the back-flight
and leaves exactly the three turns of Fig. 1.  See docs/decisions.md.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..problem.problem import SearchProblem
from .spec import BILPSpec, ConstraintFamily, VariableBlock, inf_array
from .transforms import merge_identical_rows


def paper_times(problem: SearchProblem) -> list[int]:
    """Time indices of the ``z_v`` block: ``[-1, 0,] 1..K``."""
    pre: list[int] = []
    if problem.start_nodes is not None:
        pre = ([-1] if problem.fixed_wing else []) + [0]
    return pre + list(range(1, problem.K + 1))


def _select(times: list[int], wanted: list[int]) -> sp.csr_matrix:
    """``(len(wanted), len(times))`` 0/1 matrix picking each wanted time."""
    pos = {t: i for i, t in enumerate(times)}
    cols = np.array([pos[t] for t in wanted], dtype=np.int64)
    return sp.csr_matrix((np.ones(cols.size), (np.arange(cols.size), cols)), shape=(cols.size, len(times)))


def build_paper(problem: SearchProblem, corrected: bool = True, reduced: bool = False,
                keep_nodes: np.ndarray | None = None, name: str | None = None) -> BILPSpec:
    """Eqs. (9)-(18); ``corrected=False`` keeps the printed (14); ``reduced`` gives ``paper-reduced``;
    ``keep_nodes`` (``(K, n)`` bool, with ``reduced``) removes further (node, step) pairs (state fixing)."""
    n, K = problem.n, problem.K
    times = paper_times(problem)
    T = len(times)
    first = times.index(1)
    nz_full = T * n
    A = problem.adjacency.astype(np.float64)            # hover loops only for a rotary wing
    I_n = sp.identity(n, format="csr")
    ones_row = sp.csr_matrix(np.ones((1, n)))

    # which (time, node) slots get a variable
    keep = np.ones((T, n), dtype=bool)
    if reduced:
        keep[first:] = problem.structure.alive_nodes()
        if keep_nodes is not None:
            keep[first:] &= keep_nodes
    keep_cols = np.flatnonzero(keep.ravel())
    slot_t = np.repeat(np.arange(T), n)[keep_cols]
    slot_v = np.tile(np.arange(n), T)[keep_cols]
    nz = keep_cols.size

    # (10) coverage over the kept slots, elements merged in the reduced model
    C = sp.hstack([sp.csr_matrix((problem.elements.num_elements, first * n)), problem.elements.coverage],
                  format="csr")[:, keep_cols]
    weights = problem.elements.weights
    group = np.arange(weights.size)
    if reduced:
        C, weights, group = merge_identical_rows(C, weights)
    E = weights.size
    nvar = nz + E

    def zrows(M: sp.spmatrix) -> sp.csr_matrix:       # rows over the full z_v grid -> kept columns + z_e
        M = sp.csr_matrix(M)[:, keep_cols]
        return sp.hstack([M, sp.csr_matrix((M.shape[0], E))], format="csr")

    ids = problem.nodes

    def tv(eq, ts):     # labels (eq)[t=.., v=..] for rows laid out time-major over the model nodes
        return tuple(f"{eq}[t={t},v={int(v)}]" for t in ts for v in ids)

    fams: list[ConstraintFamily] = []
    fams.append(ConstraintFamily("coverage", "(10)", sp.hstack([C, -sp.identity(E, format="csr")], format="csr"),
                                 np.zeros(E), inf_array(E), "an element counts only if some waypoint sees it",
                                 row_labels=tuple(f"(10)[e={e}]" for e in range(E))))
    M11 = sp.kron(sp.identity(T), ones_row, format="csr")
    fams.append(ConstraintFamily("one_node_per_step", "(11)", zrows(M11), inf_array(T, -1), np.ones(T),
                                 "at most one waypoint per time", row_labels=tuple(f"(11)[t={t}]" for t in times)))
    pairs = [t for t in times if t >= (0 if problem.start_nodes is not None else 1) and t + 1 in times]
    D = _select(times, pairs) - _select(times, [t + 1 for t in pairs])
    fams.append(ConstraintFamily("walk_continues", "(12)", zrows(sp.kron(D, ones_row, format="csr")),
                                 inf_array(len(pairs), -1), np.zeros(len(pairs)), "no gap once the walk has begun",
                                 row_labels=tuple(f"(12)[t={t}]" for t in pairs)))
    if reduced:
        # row v: z_v^t - sum_v' a_vv' z_v'^{t+1} <= 0 (a_vv = 1 is a rotary wing's hover)
        M13 = sp.kron(_select(times, pairs), I_n) - sp.kron(_select(times, [t + 1 for t in pairs]), A)
        fams.append(ConstraintFamily("adjacency", "(13')", zrows(M13.tocsr()), inf_array(len(pairs) * n, -1),
                                     np.zeros(len(pairs) * n), "z_v^t <= sum of its neighbours at t+1 (sparse (13))",
                                     row_labels=tv("(13')", pairs)))
    else:
        Abar = sp.csr_matrix(1.0 - A.toarray())
        Abar.eliminate_zeros()
        M13 = sp.kron(_select(times, pairs), I_n) + sp.kron(_select(times, [t + 1 for t in pairs]), Abar)
        fams.append(ConstraintFamily("adjacency", "(13)", zrows(M13.tocsr()), inf_array(len(pairs) * n, -1),
                                     np.ones(len(pairs) * n), "z_v^t and a non-neighbour at t+1 exclude each other",
                                     row_labels=tv("(13)", pairs)))
    notes = []
    if problem.fixed_wing:
        mids = [t for t in times if t - 1 in times and t + 1 in times]
        A14 = (A + I_n) if corrected else A
        M14 = sp.kron(_select(times, [t - 1 for t in mids]), I_n) + sp.kron(_select(times, [t + 1 for t in mids]), A14)
        fams.append(ConstraintFamily(
            "kinematics", "(14)", zrows(M14.tocsr()), inf_array(len(mids) * n, -1), np.ones(len(mids) * n),
            "no sharp turn and no back-flight (closed neighbourhood)" if corrected
            else "no sharp turn (as printed: a_vv = 0 admits v -> w -> v)", row_labels=tv("(14)", mids)))
    else:
        notes.append("(14) omitted: with psi = 1 (rotary wing) it is implied by (11)")
    rbar = np.concatenate([np.zeros(first * n, dtype=bool), ~problem.reach.ravel()])[keep_cols]
    if rbar.any():
        row = sp.csr_matrix(np.concatenate([rbar.astype(float), np.zeros(E)])[None, :])
        fams.append(ConstraintFamily("relocation", "(15)", row, np.zeros(1), np.zeros(1),
                                     "no waypoint before the node can be reached at s_reloc", row_labels=("(15)",)))
    if problem.start_nodes is not None:
        prev, v0 = problem.start_nodes
        full = [times.index(0) * n + v0] + ([times.index(-1) * n + prev] if problem.fixed_wing else [])
        pos = np.searchsorted(keep_cols, full)
        M16 = sp.csr_matrix((np.ones(len(full)), (np.arange(len(full)), pos)), shape=(len(full), nvar))
        fams.append(ConstraintFamily("connecting", "(16)", M16, np.ones(len(full)), np.ones(len(full)),
                                     "the stage continues from v_-1, v_0", row_labels=("(16)[v_0]", "(16)[v_-1]")[:len(full)]))
    if K >= 2:
        row = sp.csr_matrix(np.concatenate([(slot_t >= first).astype(float), np.zeros(E)])[None, :])
        fams.append(ConstraintFamily("two_waypoints", "(17)", row, np.full(1, 2.0), inf_array(1),
                                     "leave two waypoints to connect the next stage", row_labels=("(17)",)))
    if reduced:
        fams = [_drop_empty_rows(f) for f in fams]
        notes.append(f"{problem.elements.num_elements} elements merged into {E}; "
                     f"{nz_full - nz} of {nz_full} (node, time) pairs pruned")

    c = np.concatenate([np.zeros(nz), weights])
    if reduced:
        zv = VariableBlock("z_v", 0, (nz,), (np.array([f"{times[t]}:{problem.nodes[v]}" for t, v in
                                                        zip(slot_t, slot_v)]),), "platform at node v at time t")
    else:
        zv = VariableBlock("z_v", 0, (T, n), (np.array(times), problem.nodes), "platform at node v at time t")
    blocks = (zv, VariableBlock("z_e", nz, (E,), (np.arange(E),),
                                "element e covered" + (" (merged elements)" if reduced else "")))
    col_of = np.full(nz_full, -1, dtype=np.int64)
    col_of[keep_cols] = np.arange(nz)

    def decode(x: np.ndarray) -> tuple[list[int], list[int]]:
        on = np.flatnonzero(x[:nz] > 0.5)
        on = on[slot_t[on] >= first]
        order = np.argsort(slot_t[on], kind="stable")
        on = on[order]
        return [int(times[slot_t[j]]) for j in on], [int(slot_v[j]) for j in on]

    def encode(steps: list[int], nodes: list[int]) -> np.ndarray:
        x = np.zeros(nvar)
        hits = [(first + k - 1) * n + i for k, i in zip(steps, nodes)]
        if problem.start_nodes is not None:
            prev, v0 = problem.start_nodes
            hits.append(times.index(0) * n + v0)
            if problem.fixed_wing:
                hits.append(times.index(-1) * n + prev)
        cols = col_of[hits]
        if (cols < 0).any():
            raise ValueError("the walk uses a (node, time) pair the reduced model pruned")
        x[cols] = 1.0
        x[nz:] = (C @ x[:nz] > 0.5).astype(float)
        return x

    name = name or ("paper-reduced" if reduced else ("paper-corrected" if corrected else "paper"))
    return BILPSpec(
        name=problem.scenario.name, formulation=name, blocks=blocks, families=tuple(fams), objective=c,
        col_lower=np.zeros(nvar), col_upper=np.ones(nvar), integrality=np.ones(nvar, dtype=bool),
        decode_path=decode, encode_walk=encode, problem=problem, notes=tuple(notes),
        meta={"element_group": group},
    )


def _drop_empty_rows(f: ConstraintFamily) -> ConstraintFamily:
    keep = np.diff(f.A.indptr) > 0
    if keep.all():
        return f
    labels = None if f.row_labels is None else tuple(lab for lab, k in zip(f.row_labels, keep) if k)
    return ConstraintFamily(f.name, f.equation, f.A[keep], f.lower[keep], f.upper[keep], f.description, f.kind, labels)
