"""The team model: one walk block per aircraft, shared coverage rows, and separation.

Built from the single-aircraft formulations, unchanged: each member's spec (``paper-corrected``,
``paper-reduced``, ``flow`` or ``flow-occupancy``) contributes its walk rows (11)-(17) or its flow rows
on its own columns, block-diagonally.  Coverage is rebuilt over the shared elements:

* (10, team) ``z_e <= sum_m sum_{cols of m} C^m_{g_m(e), col} x^m_col`` for every shared element ``e``,
  where ``C^m`` is member ``m``'s coverage matrix (visits for the paper's rows, entries for ``flow``) and
  ``g_m`` maps the element to its (merged) row of that member; an element some member cannot see is
  simply absent from that member's sum;
* (sep) ``sum_m occ^m_{k,v} <= 1`` for every step ``k`` and lattice node ``v`` two or more members can
  occupy: no two aircraft on one node at one step (on by default; members on one lattice only).

The objective is ``max sum_e w_e z_e`` over the shared elements: each element counts once, however
many aircraft see it.  The spec compiles to every MILP backend like a single-aircraft spec.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np
import scipy.sparse as sp

from ..defaults import DEFAULT_FORMULATION
from ..errors import InputError
from .algebra import Rows, equation
from .registry import build_spec
from .spec import BILPSpec, VariableBlock, inf_array

#: formulations that have a team version (the fixing ones fix against a single aircraft's bound)
TEAM_FORMULATIONS = ("paper-corrected", "paper-reduced", "flow", "flow-occupancy")


@dataclass(frozen=True, eq=False)
class _Layout:
    specs: tuple[BILPSpec, ...]
    offsets: tuple[int, ...]      # first column of member m's walk variables
    walk_cols: tuple[int, ...]    # number of walk (non z_e) columns of member m
    E: int

    @property
    def oz(self) -> int:
        return self.offsets[-1] + self.walk_cols[-1]

    @property
    def nvar(self) -> int:
        return self.oz + self.E


def _walk_columns(spec: BILPSpec) -> int:
    ze = next(b for b in spec.blocks if b.name == "z_e")
    assert ze.offset + ze.size == spec.num_vars, "z_e is the last block of every member formulation"
    return ze.offset


@equation("coverage", "(10, team)", r"z_e \leq \sum_{m} \sum_{j} C^m_{g_m(e), j}\, x^m_j", r"e \in E",
          "eq. (10) over the team: covered if some aircraft sees it")
def team_coverage(team, lay: _Layout) -> Rows:
    """``z_e <= sum over members of the member's coverage terms for e``: covered if some aircraft sees it."""
    blocks = []
    for spec, off, nw, idx in zip(lay.specs, lay.offsets, lay.walk_cols, team.member_elements):
        cov = next(f for f in spec.families if f.name == "coverage").A.tocsr()[:, :nw]   # member rows x walk cols
        group = np.asarray(spec.meta["element_group"])                                     # member element -> row
        ok = group >= 0
        # shared element e <- member element i (idx[i] = e) <- member row group[i]
        P = sp.csr_matrix((np.ones(int(ok.sum())), (idx[ok], group[ok])), shape=(lay.E, cov.shape[0]))
        M = (P @ cov).tocsr()
        M.data[:] = np.minimum(M.data, 1.0)         # identical rows merged twice would count twice; a 0/1 pattern
        blocks.append(sp.hstack([sp.csr_matrix((lay.E, off)), M, sp.csr_matrix((lay.E, lay.oz - off - nw))],
                                format="csr"))
    C = sum(blocks[1:], blocks[0])
    A = sp.hstack([C, -sp.identity(lay.E, format="csr")], format="csr")
    return Rows(A, np.zeros(lay.E), inf_array(lay.E), tuple(f"(10,team)[e={e}]" for e in range(lay.E)),
                "an element counts once, if some aircraft sees it")


@equation("separation", "(sep)", r"\sum_{m} \mathrm{occ}^m_{k,v} \leq 1", r"k = 1..K,\ v \in V",
          "team: no two aircraft on one node at one step")
def separation(team, lay: _Layout) -> Rows | None:
    """``sum_m occ^m_{k,v} <= 1``: no two aircraft on one lattice node at one step."""
    if not (team.separation and team.same_lattice and len(team.members) > 1):
        return None
    keys, cols = [], []
    for m, (spec, off) in enumerate(zip(lay.specs, lay.offsets)):
        ks, vs, cs = spec.meta["occupancy"]
        lat_ids = team.members[m].nodes[vs]
        keys.append(np.stack([ks, lat_ids, np.full(ks.size, m)], axis=1))
        cols.append(off + cs)
    K = np.concatenate(keys)
    C = np.concatenate(cols)
    pair, row = np.unique(K[:, :2], axis=0, return_inverse=True)
    row = row.ravel()
    # keep the (k, node) pairs two or more members can occupy
    by_member = np.unique(np.stack([row, K[:, 2]], axis=1), axis=0)
    shared = np.bincount(by_member[:, 0], minlength=pair.shape[0]) > 1
    if not shared.any():
        return None
    new_row = np.full(pair.shape[0], -1)
    new_row[shared] = np.arange(int(shared.sum()))
    keep = shared[row]
    A = sp.csr_matrix((np.ones(int(keep.sum())), (new_row[row[keep]], C[keep])), shape=(int(shared.sum()), lay.nvar))
    labels = tuple(f"(sep)[k={int(k)},v={int(v)}]" for k, v in pair[shared])
    r = int(shared.sum())
    return Rows(A, inf_array(r, -1), np.ones(r), labels, "no two aircraft on one node at one step")


@dataclass(eq=False)
class TeamSpec(BILPSpec):
    """A BILPSpec whose solution is one walk per aircraft."""

    def decode(self, x: np.ndarray):
        from ..problem.walk import make_walk

        paths = self.decode_path(np.asarray(x, dtype=float))
        return [make_walk(m, steps, nodes) for m, (steps, nodes) in zip(self.problem.members, paths)]

    def encode(self, walks) -> np.ndarray:
        from ..problem.walk import model_path

        return self.encode_walk([(w.steps, model_path(m, w)) for m, w in zip(self.problem.members, walks)])


def build_team_spec(team, formulation: str = DEFAULT_FORMULATION) -> TeamSpec:
    """The team's BILP from each member's ``formulation``; decode gives one walk per aircraft."""
    if formulation not in TEAM_FORMULATIONS:
        raise InputError("formulation", formulation, f"has no team version; choose {', '.join(TEAM_FORMULATIONS)}")
    specs = tuple(build_spec(m, formulation) for m in team.members)
    if len(specs) == 1:
        # a team of one is one aircraft: its model is the single spec itself (the same columns, rows and names)
        single = specs[0]
        values = {f.name: getattr(single, f.name) for f in fields(BILPSpec)}
        return TeamSpec(**{**values, "problem": team, "meta": {**single.meta, "team": True},
                           "decode_path": lambda x: [single.decode_path(x)],
                           "encode_walk": lambda paths: single.encode_walk(*paths[0])})
    walk_cols = tuple(_walk_columns(s) for s in specs)
    offsets = tuple(int(v) for v in np.concatenate([[0], np.cumsum(walk_cols)[:-1]]))
    lay = _Layout(specs, offsets, walk_cols, team.num_elements)
    fams = []
    for j, (spec, off, nw) in enumerate(zip(specs, offsets, walk_cols)):
        for f in spec.families:
            if f.name == "coverage":
                continue
            A = f.A.tocsr()
            if A[:, nw:].nnz:
                raise InputError("formulation", formulation, f"family {f.name} uses z_e; it has no team version")
            A = sp.hstack([sp.csr_matrix((f.rows, off)), A[:, :nw], sp.csr_matrix((f.rows, lay.nvar - off - nw))],
                          format="csr")
            labels = tuple(f"a{j + 1}:{f.label(i)}" for i in range(f.rows))
            fams.append(replace(f, name=f"{f.name}[a{j + 1}]", A=A, row_labels=labels))
    coverage = team_coverage(team, lay)
    fams.append(coverage)
    sep = separation(team, lay)
    if sep is not None:
        fams.append(sep)
    blocks = []
    for j, (spec, off) in enumerate(zip(specs, offsets)):
        for b in spec.blocks:
            if b.name != "z_e":
                blocks.append(replace(b, name=f"{b.name}_a{j + 1}", offset=off + b.offset))
    blocks.append(VariableBlock("z_e", lay.oz, (lay.E,), (np.arange(lay.E),), "shared element covered", binary=False,
                                axes=("e",)))
    integ = np.concatenate([s.integrality[:nw] for s, nw in zip(specs, walk_cols)] + [np.zeros(lay.E, dtype=bool)])
    implied = np.concatenate([(s.implied_integer[:nw] if s.implied_integer is not None else np.zeros(nw, dtype=bool))
                              for s, nw in zip(specs, walk_cols)] + [np.ones(lay.E, dtype=bool)])
    c = np.concatenate([np.zeros(lay.oz), team.weights])

    def decode_team(x):
        return [s.decode_path(np.concatenate([x[off:off + nw], np.zeros(s.num_vars - nw)]))
                for s, off, nw in zip(specs, offsets, walk_cols)]

    def encode_team(paths):
        x = np.zeros(lay.nvar)
        for s, off, nw, (steps, nodes) in zip(specs, offsets, walk_cols, paths):
            x[off:off + nw] = s.encode_walk(steps, nodes)[:nw]
        x[lay.oz:] = (coverage.A[:, :lay.oz] @ x[:lay.oz] > 0.5).astype(float)
        return x

    spec = TeamSpec(
        name=team.scenario.name, formulation=f"{formulation} (team of {len(specs)})", blocks=tuple(blocks),
        families=tuple(fams), objective=c, col_lower=np.zeros(lay.nvar), col_upper=np.ones(lay.nvar),
        integrality=integ, implied_integer=implied, decode_path=decode_team, encode_walk=encode_team, problem=team,
        notes=tuple(f"aircraft {j + 1}: {s.size().format()}" for j, s in enumerate(specs)),
        meta={"degenerate_lp": any(s.meta.get("degenerate_lp") for s in specs), "team": True,
              # CP-SAT with one worker has no LP bound unless the model is linearised (docs/solvers.md)
              "cpsat_parameters": {"linearization_level": 2}},
    )
    return spec
