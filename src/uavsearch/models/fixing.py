"""Bound-based state fixing: a problem-specific presolve that needs an incumbent.

For every (state, step) pair the longest-path bound run forward and backward
(:class:`~uavsearch.native.bounds.ThroughBounds`) bounds the coverage of any
walk through it.  Given an incumbent of value ``z*``, a pair whose bound is
below ``z*`` lies on no walk better than the incumbent, so its variable is
removed; the objective cutoff row

    (cutoff)   sum_e w_e z_e >= z* - eps          (eps = 1e-9 of the total mass)

keeps the solver from exploring below the incumbent.  Every optimal walk
survives: each of its pairs has a bound at least the optimum, which is at
least ``z*``.  The incumbent itself survives too (its pairs' bounds are at
least its value), so it is a valid MIP start.

The incumbent is the best of the DP's argmax walks, a pilot-method rollout
and the walks of a subgradient method on the root bound (``"auto"``), or a
walk the caller passes (e.g. a short ``bnb`` run or the greedy walk), or
both.  Its time is part of the model-build time, and the formulation is its
own column in every comparison: the work is done by the presolve, not by the
MILP solver, and the report says so.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from ..defaults import FIX_TOLERANCE
from ..errors import InputError
from ..native.bounds import ThroughBounds
from ..problem.walk import Walk, walk_objective
from .algebra import Rows, equation
from .spec import BILPSpec, inf_array



#: the element-memory DP of ``elementary=True`` fixing: labels per state, 64-element words of memory, DSSR rounds
ELEMENTARY_FIXING = {"labels": 256, "words": 2, "iterations": 12}


#: the element-memory DP from both ends of ``method="bidirectional"`` fixing (:mod:`uavsearch.native.bidirectional`):
#: labels per state, words of memory, DSSR rounds, elements added per round (24, not 8: dense K = 16 in half the time,
#: the same pairs or fewer; docs/solvers.md)
BIDIRECTIONAL_FIXING = {"labels": 256, "words": 4, "iterations": 40, "grow": 24}

#: the through-state bounds a fixing may use: the pairwise DP (with its own prices), the backward element-memory
#: DP on top, or bnb's root prices and incumbent with the element-memory DP from both ends, joined at every step
FIXING_METHODS = ("pairwise", "elementary", "bidirectional")


def state_fixing(problem, incumbent="auto", elementary: bool = False, method: str | None = None,
                 time_limit: float | None = None):
    """``(keep, info)``: the (K, num_states) pairs that can lie on a walk at least as good as the incumbent.

    ``incumbent`` is ``"auto"`` (the bound's own heuristics), a :class:`Walk`, or a
    ``(Walk, "source")`` pair; ``None`` is refused, because fixing needs a value to fix against.
    ``method`` (:data:`FIXING_METHODS`; ``elementary=True`` is ``"elementary"``):

    * ``"pairwise"``: the pairwise DP forward and backward, with 40 subgradient steps of its own;
    * ``"elementary"``: lowered further by the element-memory DP
      (:meth:`~uavsearch.native.bounds.ThroughBounds.tighten_elementary`, :data:`ELEMENTARY_FIXING`), which pays
      each remembered element once along a walk's suffix;
    * ``"bidirectional"``: bnb's root work first (its prices and its incumbent: greedy, beam and DP walks;
      :meth:`~uavsearch.native.bounds.ThroughBounds.use_search_root`), then the element-memory DP from both ends
      (:meth:`~uavsearch.native.bounds.ThroughBounds.tighten_bidirectional`, :data:`BIDIRECTIONAL_FIXING`): every
      pair's bound is the join of its best prefix and suffix labels, each remembered element paid once.
      ``time_limit`` (seconds): its DSSR stops between rounds when the time is up, and the joins at every step run
      only when the time left allows them (six rounds' worth); the bounds are valid whenever it stops.
    """
    if incumbent is None:
        raise InputError("incumbent", None, "bound-based state fixing needs an incumbent walk (or 'auto')")
    method = ("elementary" if elementary else "pairwise") if method is None else method
    if method not in FIXING_METHODS:
        raise InputError("fixing method", method, f"must be one of {', '.join(FIXING_METHODS)}")
    t0 = time.perf_counter()
    # the bidirectional fixing takes bnb's root prices below instead of the bound's own subgradient steps
    tb = ThroughBounds(problem, **({"iterations": 0} if method == "bidirectional" else {}))
    source = "dp-heuristics"
    if method == "bidirectional":
        from ..native.search import BranchAndBound

        root = BranchAndBound(problem, bound=tb.bm, state_fixing=False)     # the fixing is done here
        root.prepare()
        before = tb.walk_value
        tb.use_search_root(root)
        if tb.walk_value > before:
            source = "bnb-root-heuristics"
    value, walk = tb.walk_value, tb.walk
    given = incumbent
    if isinstance(incumbent, tuple):
        given, label = incumbent
    else:
        label = "given walk"
    if isinstance(given, Walk):
        v = walk_objective(problem, given)
        if v > value:
            value, source, walk = v, label, [(k, problem.index_of(n)) for k, n in zip(given.steps, given.nodes)]
    elif given != "auto":
        raise InputError("incumbent", given, "must be 'auto' or a Walk")
    if walk is None:
        raise InputError("incumbent", incumbent, "no feasible walk found to fix against")
    memory = None
    if method == "elementary":
        memory = tb.tighten_elementary(value, rel_tol=FIX_TOLERANCE, **ELEMENTARY_FIXING)
    elif method == "bidirectional":
        left = None if time_limit is None else max(time_limit - (time.perf_counter() - t0), 0.0)
        memory = tb.tighten_bidirectional(value, rel_tol=FIX_TOLERANCE, time_limit=left, **BIDIRECTIONAL_FIXING)
        if tb.walk_value > value:                      # the DSSR found a better walk: fix against it
            value, walk, source = tb.walk_value, tb.walk, "element-memory DP walk"
    keep = tb.keep(value, FIX_TOLERANCE)
    alive = problem.structure.alive.reshape(keep.shape)
    info = {
        "incumbent_value": value, "incumbent_source": source, "incumbent_path": walk,
        "root_bound": tb.root_bound, "plain_root_bound": tb.plain_root_bound,
        "pairs_kept": int(keep.sum()), "pairs_alive": int(alive.sum()),
        "fixing_seconds": time.perf_counter() - t0, "method": method,
        **({"elementary": memory} if memory is not None else {}),
        "cutoff": value - FIX_TOLERANCE * max(tb.total, 1e-300),
    }
    return keep.reshape(problem.K, -1), info


@equation("objective_cutoff", "(cutoff)", r"\sum_{e \in E} w_e z_e \geq z^\ast - \varepsilon", "",
          "bound-based state fixing (docs/solvers.md)", kind="cut")
def objective_cutoff(spec: BILPSpec, cutoff: float) -> Rows:
    """``sum_e w_e z_e >= z* - eps``: no walk worse than the incumbent ``z*`` (a valid cut, kind "cut")."""
    obj = sp.csr_matrix(spec.objective[None, :])
    obj.eliminate_zeros()
    return Rows(obj, np.full(1, cutoff - spec.objective_offset), inf_array(1), ("(cutoff)",),
                "no walk worse than the incumbent (a valid cut: bound-based fixing)")


def with_cutoff(spec: BILPSpec, info: dict) -> BILPSpec:
    """Add the objective cutoff row and the fixing's record to ``spec``."""
    fam = objective_cutoff(spec, info["cutoff"])
    kept = info["pairs_kept"]
    of = f" of {info['pairs_alive']}" if info["pairs_alive"] is not None else ""
    note = (f"state fixing against incumbent {info['incumbent_value']:.6g} ({info['incumbent_source']}): "
            f"{kept}{of} (state, step) pairs kept, root bound {info['root_bound']:.6g}, "
            f"{info['fixing_seconds']:.3f} s")
    return replace(spec, families=spec.families + (fam,), notes=spec.notes + (note,),
                   meta={**spec.meta, "fixing": {k: v for k, v in info.items() if k != "incumbent_path"},
                         "incumbent_path": info["incumbent_path"],
                         # CP-SAT with one worker keeps only a trivial objective bound unless the whole
                         # model is linearised into its LP; the fixed models are small, so that is cheap
                         # (dense-0 K = 10: not proved in 60 s -> proved in 9.6 s).
                         "cpsat_parameters": {"linearization_level": 2}})
