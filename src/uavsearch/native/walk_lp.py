"""The LP over walks: the exact Lagrangian dual of bnb's bound, by column generation.

bnb's root bound is, for prices ``0 <= lam <= w`` on the elements,

    B(lam) = sum_e (w_e - lam_e) + max over walks W of sum_e lam_e runs_e(W),

where ``runs_e(W)`` is how often ``W`` sees ``e`` at a step after a step that did not (what the pairwise DP
counts).  Its best value over all prices, ``min_lam B(lam)``, is by LP duality the optimum of the
Dantzig-Wolfe master

    max  sum_e w_e y_e
    s.t. y_e - sum_W runs_e(W) x_W <= 0     (pi_e)      for every element e
         sum_W x_W = 1                     (sigma)
         0 <= y <= 1,  x >= 0,

an LP over mixtures of walks.  Column generation solves it exactly: the restricted master (HiGHS, warm
started) gives prices ``pi``; the pairwise DP priced with ``min(pi, w)`` finds the walk of largest reduced
cost and evaluates ``B`` there, a valid bound at every iteration.  It stops when the restricted master's
value (a lower bound on the dual) meets the best ``B`` (an upper bound on it).  Wentges' smoothing prices
the DP also at ``a pi_best + (1 - a) pi``, which damps the duals' oscillation.

This is the strongest bound any prices give (the subgradient method of bnb approaches it from above);
what stays between it and the optimum is the relaxation's own gap: a mixture of walks, each of which sees
part of the mass more than once, is credited with the union.  No price vector can close that.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .._highs import new_highs


@dataclass
class MasterResult:
    """What a column generation over walks found: ``bound``, the least Lagrangian bound met (a valid upper bound on
    the optimum at any stop); ``lp_value``, the restricted master's optimum (``bound - lp_value`` is what is left to
    close; ``converged`` when it is within the tolerance); ``value``, the best (or given) solution's value."""

    bound: float
    lp_value: float
    converged: bool
    iterations: int
    columns: int
    seconds: float
    value: float


@dataclass
class WalkLPResult(MasterResult):
    """The LP over one aircraft's walks: ``walk``/``value``, the best walk met; ``subgradient_bound``, bnb's root
    bound (100 subgradient steps), the start."""

    walk: list[tuple[int, int]]
    subgradient_bound: float
    prices: np.ndarray = field(repr=False)
    #: the master's optimum as a mixture of walks, ``(weight, walk)`` with weight > 0, heaviest first: what the
    #: relaxation credits (each walk's runs, weighted, capped at 1 per element) and no single walk achieves
    mixture: list[tuple[float, list[tuple[int, int]]]] = field(repr=False, default_factory=list)
    trace: list[tuple[float, float, float]] = field(repr=False, default_factory=list)  # (seconds, lp, bound)


class WalkMaster:
    """A restricted master LP over walks, grown column by column (HiGHS, warm started)::

        max  sum_e w_e y_e
        s.t. y_e - sum_c a_ec x_c <= 0        (pi_e)      for every element e
             sum_{c in group g} x_c = n_g     (sigma_g)   for every group of interchangeable aircraft
             0 <= y <= 1,  x >= 0

    A column is one walk of one group, ``a_ec`` what it credits element ``e`` (bnb's runs for the LP over one
    aircraft's walks, 0/1 coverage for the team's set-packing master, :mod:`.team_lp`).  It is kept in units of
    the map's mass, since HiGHS's tolerances are absolute and a late-mission map may weigh 1e-6; its values and
    duals come back in the map's units.
    """

    def __init__(self, w: np.ndarray, sizes) -> None:
        import highspy

        self.w = np.asarray(w, dtype=np.float64)
        self.E, self.sizes = self.w.size, [int(n) for n in sizes]
        self.scale = max(float(self.w.sum()), 1e-300)
        self.h = h = new_highs()
        h.setOptionValue("presolve", "off")        # grown a column at a time: every solve starts from the last basis
        h.setOptionValue("simplex_strategy", 4)    # primal simplex: added columns keep the last basis primal feasible
        self._inf = highspy.kHighsInf
        # the convexity rows first (rows 0..G-1); an element's y and its row come in with the first column that
        # credits it: an element no column credits has y = 0 and the price w_e (its y's reduced cost at zero)
        for n in self.sizes:
            h.addRow(float(n), float(n), 0, np.zeros(0, dtype=np.int32), np.zeros(0))
        #: the rows before the element rows: the convexity rows, and any a subclass adds right after them
        self.base = len(self.sizes)
        self.row_of = np.full(self.E, -1, dtype=np.int64)      # element -> its row, -1 while uncredited
        self.y_col = np.full(self.E, -1, dtype=np.int64)       # element -> its y's HiGHS column, -1 while uncredited
        self.elements: list[int] = []                          # the elements with a row, in row order
        self.n_cols = 0                                        # HiGHS columns: the y's and the x's, interleaved
        self.x_col: list[int] = []                             # the HiGHS column of each master column
        self.keys: set = set()
        #: the columns in order: ``(group, element ids, coefficients, payload)``
        self.columns: list[tuple[int, np.ndarray, np.ndarray, object]] = []

    @property
    def size(self) -> int:
        return len(self.columns)

    def _rows_for(self, idx: np.ndarray) -> None:
        """Give every element of ``idx`` without one its ``y`` (cost ``-w_e``, in [0, 1]) and its row
        ``y_e - sum_c a_ec x_c <= 0``."""
        fresh = idx[self.row_of[idx] < 0]
        if not fresh.size:
            return
        h = self.h
        m = fresh.size
        h.addVars(m, np.zeros(m), np.ones(m))
        cols = np.arange(self.n_cols, self.n_cols + m, dtype=np.int32)
        h.changeColsCost(m, cols, -self.w[fresh] / self.scale)          # HiGHS minimises: -sum w y
        self.y_col[fresh] = cols
        self.n_cols += m
        first = h.getNumRow()
        starts = np.arange(m, dtype=np.int32)
        h.addRows(m, np.full(m, -self._inf), np.zeros(m), m, starts, cols, np.ones(m))
        self.row_of[fresh] = np.arange(first, first + m)
        self.elements.extend(int(e) for e in fresh)

    def add(self, group: int, key, idx: np.ndarray, coef: np.ndarray, payload=None) -> bool:
        """Add a column of ``group`` crediting ``coef`` to elements ``idx``, unless ``(group, key)`` is in."""
        if (group, key) in self.keys:
            return False
        self.keys.add((group, key))
        idx = np.asarray(idx, dtype=np.int64)
        coef = np.asarray(coef, dtype=np.float64)
        self._rows_for(idx)
        self.columns.append((group, idx, coef, payload))
        more_rows, more_coef = self._extra_rows(group, idx, coef)
        rows = np.concatenate([self.row_of[idx], [group], more_rows]).astype(np.int32)
        self.h.addCol(0.0, 0.0, self._inf, rows.size, rows, np.concatenate([-coef, [1.0], more_coef]))
        self.x_col.append(self.n_cols)
        self.n_cols += 1
        return True

    def _extra_rows(self, group: int, idx: np.ndarray, coef: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The column's entries in the rows a subclass adds after the convexity rows (none here)."""
        return np.zeros(0, dtype=np.int64), np.zeros(0)

    def solve(self) -> tuple[float, np.ndarray, np.ndarray]:
        """``(value, pi, x)``: the restricted master's optimum, the element prices ``pi >= 0`` (``w_e`` where no
        column credits ``e``) and the columns' weights."""
        import highspy

        h = self.h
        h.run()
        if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            raise RuntimeError(f"the restricted master LP ended {h.modelStatusToString(h.getModelStatus())}")
        sol = h.getSolution()
        x = np.asarray(sol.col_value)[np.asarray(self.x_col, dtype=np.int64)]
        pi = self.w.copy()
        if self.elements:
            # the duals of the <= rows of a minimisation are <= 0: pi = -dual
            els = np.asarray(self.elements)
            dual = np.asarray(sol.row_dual)[self.row_of[els]]
            pi[els] = np.maximum(-dual, 0.0) * self.scale
        return -float(h.getInfo().objective_function_value) * self.scale, pi, x

    def clip(self, prices: np.ndarray) -> np.ndarray:
        """Prices as the pricing takes them: the element prices in ``[0, w]`` (a subclass with more duals clips its
        own, :class:`~.team_cuts.CutMaster`)."""
        return np.minimum(prices, self.w)

    def mixture(self, x: np.ndarray, group: int = 0) -> list:
        """The master's optimum ``x`` (of its first ``len(x)`` columns) in ``group`` as ``(weight, payload)`` with
        weight > 0, heaviest first."""
        return sorted(((float(xj), c[3]) for xj, c in zip(x, self.columns) if c[0] == group and xj > 1e-9),
                      key=lambda m: -m[0])


@dataclass
class Generation:
    """How :func:`generate` ended: the last restricted master's value and weights, the least bound met and its
    prices, whether the two met, the iterations and the trace ``(seconds, lp, bound)``."""

    lp: float
    x: np.ndarray
    bound: float
    prices: np.ndarray
    converged: bool
    iterations: int
    trace: list


def generate(master: WalkMaster, price, add, bound: float, prices: np.ndarray, rel_tol: float, smoothing: float,
             max_iterations: int, expired, floor: float = -np.inf, t0: float | None = None) -> Generation:
    """Column generation on ``master`` (the one loop of the LP over walks and of the team's master).

    Each iteration solves the restricted master, prices its duals and Wentges' smoothed duals
    (``smoothing * best + (1 - smoothing) * pi``) with ``price(pi) -> (bound at pi, new columns)``, keeps the least
    bound and its prices, and adds the new columns with ``add(column) -> bool``.  It stops when the master's value
    meets the bound (``converged``), when the bound is within ``rel_tol`` of ``floor`` (a known solution: nothing
    left to certify), at ``max_iterations``, when ``expired()``, or when no new column comes in.
    """
    t0 = time.perf_counter() if t0 is None else t0
    lp, x, it, trace, converged = -np.inf, np.zeros(0), 0, [], False
    while it < max_iterations:
        it += 1
        lp, pi, x = master.solve()
        new = []
        for at in (pi, smoothing * prices + (1 - smoothing) * pi):
            b, cols = price(at)
            if b < bound:
                bound, prices = b, master.clip(at)
            new += cols
            if expired():
                break
        trace.append((time.perf_counter() - t0, lp, bound))
        converged = bound - lp <= rel_tol * abs(bound)
        if converged or bound - floor <= rel_tol * abs(bound) or expired():
            break
        added = False
        for col in new:
            added |= add(col)
        if not added:                              # every column the prices ask for is in: the master is stuck
            break
    return Generation(lp, x, bound, prices, converged, it, trace)


def walk_lp_bound(problem, time_limit: float | None = None,
                  rel_tol: float = 1e-6, smoothing: float = 0.5, walks_per_pricing: int = 4,
                  max_iterations: int = 10_000) -> WalkLPResult:
    """Solve the LP over walks of ``problem`` (see the module's docstring) by column generation.

    The walks' starts are bnb's root states (undominated free starts, or the start state), so the value
    bounds bnb's optimum on the same problem (after node fixing, if the caller fixed nodes).  Every pricing
    adds the best walk of each of the ``walks_per_pricing`` best roots, at the master's and at the smoothed
    prices.
    """
    from .search import BranchAndBound

    t0 = time.perf_counter()
    bb = BranchAndBound(problem, state_fixing=False)        # the LP over every root state's walks
    bm, w, E = bb.bm, bb.w, bb.bm.E
    bb.prepare()                                   # greedy incumbent and the subgradient prices: the start
    start = bb._start_arrays()
    k_from = 0 if problem.start_nodes is not None else 1

    def price(pi):
        """``(B(pi), walks)``: the bound at ``min(pi, w)`` and the maximising walks of the best roots."""
        pi = np.minimum(pi, w)
        const = float((w - pi).sum())
        V, r, ov = bm.value_to_go(pi, k_from, overlaps=True)
        roots = bb._ranked_roots(start, V, r, const, walks_per_pricing)
        if not roots:
            return -np.inf, []
        walks = [bm.argmax_walk(V, r, ov, k0, v, h, [(k0, v)] if k0 > 0 else []) for _, k0, v, h in roots]
        return roots[0][0], [wk for wk in walks if wk]

    master = WalkMaster(w, [1])

    def add(walk) -> bool:
        a = bm.runs(walk)
        idx = np.flatnonzero(a)
        return master.add(0, tuple(walk), idx, a[idx], list(walk))

    if not bb.best_path:                           # no walk at all: the problem is infeasible
        return WalkLPResult(-np.inf, -np.inf, True, 0, 0, time.perf_counter() - t0, -np.inf, [], -np.inf,
                            np.zeros(E))
    add(bb.best_path)

    def offer_and_add(walk) -> bool:
        bb._offer(walk)
        return add(walk)

    g = generate(master, price, offer_and_add, float(bb.root_bound), np.minimum(bb.lam, w), rel_tol, smoothing,
                 max_iterations, lambda: time_limit is not None and time.perf_counter() - t0 > time_limit, t0=t0)
    best_bound, best_pi, lp, converged, it, trace = g.bound, g.prices, g.lp, g.converged, g.iterations, g.trace
    mixture = master.mixture(g.x)
    return WalkLPResult(bound=best_bound, lp_value=lp, converged=converged, iterations=it, columns=master.size,
                        seconds=time.perf_counter() - t0, value=bb.best_value, walk=list(bb.best_path),
                        subgradient_bound=float(bb.root_bound), prices=best_pi, mixture=mixture, trace=trace)


__all__ = ["Generation", "MasterResult", "WalkLPResult", "WalkMaster", "generate", "walk_lp_bound"]
