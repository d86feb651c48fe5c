"""Native exact solver: depth-first branch and bound over the walk tree.

* Bound: :class:`~uavsearch.native.bounds.StateBound`, a longest path over the
  time-expanded state graph with the overlap of consecutive footprints removed,
  recomputed at every node for the elements still uncovered, and tightened by
  Lagrangian prices: for any prices ``0 <= lam <= u`` the optimum is at most
  ``sum_e max(0, u_e - lam_e)`` plus the longest path priced with ``lam``
  (a covered element is counted at least once among the "first sightings" the
  pairwise DP counts).  ``lam = u`` is the plain bound; a subgradient method at
  the root lowers the price of elements the best DP walk counts twice, and the
  descendants use ``min(lam, u)``: at the first steps and wherever more than
  ``PRICE_STEPS_TO_GO`` steps are left (:func:`default_price_depth`), their
  priced rewards kept element by element as the plain ones are.
* State fixing: after the root work, every (step, state) pair whose through-state bound
  (:class:`~uavsearch.native.bounds.ThroughBounds` with the root prices) is below the incumbent dies, and again
  against every better walk found (:meth:`BranchAndBound._fix_states`); the DPs then skip it.
* Children explored best bound first; incremental coverage counts.
* Incumbent: greedy one-step lookahead and a beam search (:mod:`.beam`), then
  the DP's argmax walk (evaluated exactly) at the nodes of the first waypoints,
  which is often optimal at once.
* Time limit: the incumbent comes back with status ``feasible`` and the bound
  proved so far (the largest bound of any subtree not yet explored), never
  ``optimal``.

It works on the problem, not on a BILP spec, and covers fixed and rotary wing,
free start, relocation (through ``R``) and start states.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..defaults import BAND_MIN_K, FIX_TOLERANCE, MIN_SOLVER_SECONDS, PRICE_DEPTH_MIN, PRICE_STEPS_TO_GO
from ..problem.kinematics import NO_HEADING
from ..problem.walk import make_walk
from .bands import PriceBands, fit_price_bands
from .beam import BEAM_WIDTH, beam_walk
from .bounds import NEG, NoStep, StateBound, StepSize, subgradient
from .elementary import DSSR_ITERATIONS, WORDS as ELEMENTARY_WORDS
from .kernels import Scratch, Settings, Stack, search_inputs
from .parallel import DepthFirstSearch, SearchTimeout


#: Greedy incumbents are run from this many best-bounded starts.
GREEDY_STARTS = 16


#: The step rule of node prices (:attr:`StepSize.RULES`): a few steps at each node, so theta shrinks after every
#: step in vain.
NODE_PRICE_RULE = "shrink-every-miss"



def default_price_depth(K: int) -> int:
    """The steps ``k < price_depth`` at which the search prices its nodes by default: the first
    ``PRICE_DEPTH_MIN``, and every step with more than ``PRICE_STEPS_TO_GO`` steps to go (:mod:`uavsearch.defaults`)."""
    return max(PRICE_DEPTH_MIN, K - PRICE_STEPS_TO_GO)


class CompiledSearch:
    """The depth-first search of :class:`BranchAndBound` in one compiled loop (:mod:`._bnb_kernel`).

    It searches a list of roots ``(bound, k, v, h)`` of one aircraft from given coverage counts and returns
    when they are all searched; between chunks of nodes it checks ``search``'s time limit (raising
    :class:`SearchTimeout` with the pending bound appended to ``search.pending``) and its incumbent (the
    shared one of a parallel search), and hands better walks to ``offer(value, walk)``.
    """

    def __init__(self, bm: StateBound, keep: bool = True, cone: bool = True, keep_prices: bool = True) -> None:
        from .kernels import compiled

        # keep: rewards and overlaps updated element by element (else multiplied out at every node);
        # cone: the DP on the nodes the walk can still reach (else on all of them); keep_prices: the priced
        # rewards kept as well (else multiplied out at every priced node); all three only for the ablation
        self.keep, self.use_cone, self.keep_prices = keep, cone, keep_prices

        self.kernel = compiled("dfs")
        self.bm = bm
        self.a = bm.kernel_arrays()
        self.moves, self.ops = search_inputs(bm)
        K, n, H, Hs, E = bm.K, bm.n, bm.H, bm.Hs, bm.E
        # -inf wherever the DP never writes (the node-steps with no live state, which it skips)
        self.V, self.Vl = np.full((K + 1, n, Hs), NEG), np.full((K + 1, n, Hs), NEG)
        self.r = np.empty(K * n)
        # overlaps stay zero without the pairwise bound
        self.ov = np.zeros(max(K - 1, 1) * n * H)
        self.u, self.lamu = np.empty(E), np.empty(E)
        # per price band (:mod:`.bands`): its kept priced rewards and overlaps, its prices min(lam, w), its constant
        self.rl = None
        self._band_buffers(1)
        self.mark = np.zeros(E, dtype=np.bool_)
        self.cone = np.zeros(n, dtype=np.int64)
        self.dist = np.full(n, -1, dtype=np.int64)
        self.layer_end = np.zeros(K + 2, dtype=np.int64)
        self.lev_b = np.empty((K + 2, H))
        self.lev_v = np.empty((K + 2, H), dtype=np.int64)
        self.lev_h = np.empty((K + 2, H), dtype=np.int64)
        self.lev_n = np.zeros(K + 2, dtype=np.int64)
        self.lev_i = np.zeros(K + 2, dtype=np.int64)
        self.node = [np.zeros(K + 2, dtype=np.int64) for _ in range(3)]
        self.node_val = np.zeros(K + 2)
        self.best_k = np.zeros(K + 1, dtype=np.int64)
        self.best_v = np.zeros(K + 1, dtype=np.int64)
        self.no_forbid = np.zeros((1, 1), dtype=np.bool_)
        self.budget = 64

    def _band_buffers(self, B: int) -> None:
        K, n, H, E = self.bm.K, self.bm.n, self.bm.H, self.bm.E
        if self.rl is not None and self.rl.shape[0] == B:
            return
        self.rl = np.empty((B, K * n))
        self.ovl = np.zeros((B, max(K - 1, 1) * n * H))
        self.lamw = np.empty((B, E))
        self.pconst = np.zeros(B)

    def forget(self, died: np.ndarray) -> None:
        """The node-steps ``died`` (``(K, n)`` bool) lost their last live state: their values go back to ``-inf``,
        which the DP, skipping them from now on, no longer writes."""
        self.V[1:][died] = NEG
        self.Vl[1:][died] = NEG

    def run(self, search, roots, counts: np.ndarray, w: np.ndarray, value0: float, offer, bands=None,
            dp_depth: int = -1, forbid: np.ndarray | None = None, on_incumbent=None) -> None:
        """``bands`` (:class:`~.bands.PriceBands`): the price vector of each step's nodes (``None``: the plain bound
        alone).  ``on_incumbent(value)``: called between chunks when the incumbent (this search's or the shared one)
        has risen since the last call, before the next chunk runs (state fixing against it)."""
        bm = self.bm
        if not roots:
            return
        roots_b = np.array([c[0] for c in roots], dtype=np.float64)
        roots_k, roots_v, roots_h = (np.array([c[i] for c in roots], dtype=np.int64) for i in (1, 2, 3))
        if not bm.fixed:
            roots_h[:] = 0
        self.lev_i[0] = 0
        self.node_val[0] = value0
        stats = np.zeros(5, dtype=np.int64)
        best = np.zeros(1)
        seen_best = NEG
        use_prices = bands is not None and bool((bands.band_of >= 0).any())
        lam = bands.lams if use_prices else self.u[None, :]
        band_of = bands.band_of if use_prices else np.full(bm.K + 1, -1, dtype=np.int64)
        self._band_buffers(lam.shape[0])
        use_forbid = forbid is not None
        forbid = forbid if use_forbid else self.no_forbid
        nk, nv, nh = self.node
        # the uncovered weights (kept up to date by the kernel, by assignment: exact)
        np.copyto(self.u, np.where(counts == 0, w, 0.0))
        if not self.use_cone:
            self.cone[:] = np.arange(bm.n)
            self.layer_end[:] = bm.n
        moves, ops = self.moves, self.ops
        # the priced rewards kept up to date as the plain ones are (with keep), for the priced bound below the root
        keep_prices = use_prices and self.keep and self.keep_prices
        np.minimum(lam, w[None, :], out=self.lamw)
        settings = Settings(w, lam, use_prices, band_of, dp_depth, forbid, use_forbid, self.keep, self.use_cone,
                            float(search.rel_gap), float(search.eps), keep_prices)
        row0 = bands.first_rows(bm.n, bm.H) if use_prices else np.zeros((2, 1), dtype=np.int64)
        scratch = Scratch(counts, self.mark, self.V, self.Vl, self.r, self.rl, self.ov, self.ovl, self.u, self.lamu,
                          self.lamw, self.pconst, row0, self.cone, self.dist, self.layer_end)
        stack = Stack(roots_b, roots_k, roots_v, roots_h, self.lev_b, self.lev_v, self.lev_h, self.lev_n, self.lev_i,
                      nk, nv, nh, self.node_val, best, self.best_k, self.best_v, stats)
        while True:
            if search._expired():
                pending = [float(roots_b[self.lev_i[0]])] if self.lev_i[0] < len(roots_b) else []
                for d in range(1, int(stats[1]) + 1):
                    if self.lev_i[d] < self.lev_n[d]:
                        pending.append(float(self.lev_b[d, self.lev_i[d]:self.lev_n[d]].max()))
                search.pending.append(pending)
                raise SearchTimeout
            # their rewards and overlaps, which the kernel updates by sums: recomputed before every chunk, so
            # rounding cannot pile up over a long search
            self.r[:] = bm.reward_op @ self.u
            if bm.pairwise:
                self.ov[:] = bm.overlap_op @ self.u
            if keep_prices:
                for b in range(self.lamw.shape[0]):
                    lu = np.where(counts == 0, self.lamw[b], 0.0)
                    self.rl[b] = bm.reward_op @ lu
                    if bm.pairwise:
                        self.ovl[b] = bm.overlap_op @ lu
                    self.pconst[b] = float((self.u - lu).sum())
            shared = search.shared.value if search.shared is not None else NEG
            best[0] = max(search.best_value, shared)
            if on_incumbent is not None and best[0] > seen_best:
                seen_best = best[0]
                on_incumbent(seen_best)
            stats[4] = 0
            before = int(stats[0])
            t = time.perf_counter()
            self.kernel(moves, ops, settings, scratch, stack, self.budget)
            dt = time.perf_counter() - t
            search.nodes += int(stats[0]) - before
            if stats[4]:
                m = int(stats[3])
                offer(float(best[0]), list(zip(self.best_k[:m].tolist(), self.best_v[:m].tolist())))
            if stats[2]:
                return
            # chunks of about 5 ms: the clock and the shared incumbent are looked at that often (a chunk that stopped
            # at a better walk says nothing about the pace)
            if not stats[4]:
                self.budget = int(min(max(self.budget * 0.005 / max(dt, 1e-6), 16), 1 << 16))


class KeptRewards:
    """One aircraft's rewards and overlaps of the uncovered weights, kept up to date as elements are covered and
    uncovered (compiled), for the longest-path bound without a matrix product per node: the same values as
    ``StateBound.value_to_go(u, ...)`` on the current ``u``.  A team's aircraft other than the last use it."""

    def __init__(self, bm: StateBound, w: np.ndarray) -> None:
        from .kernels import compiled

        self.update_kernel, self.dp_kernel, self.full_kernel = compiled("update_rewards"), compiled("cone_dp"), \
            compiled("dp")
        self.bm, self.a, self.w = bm, bm.kernel_arrays(), np.ascontiguousarray(w, dtype=np.float64)
        K, n, H = bm.K, bm.n, bm.H
        self.r = np.zeros(K * n)
        self.r2 = self.r.reshape(K, n)
        self.ov = np.zeros(max(K - 1, 1) * n * H)
        self.V = np.full((K + 1, n, bm.Hs), NEG)             # -inf where the DP never writes (dead node-steps)
        self.cone = np.zeros(n, dtype=np.int64)
        self.dist = np.full(n, -1, dtype=np.int64)
        self.layer_end = np.zeros(K + 2, dtype=np.int64)
        self.all_nodes, self.all_layers = np.arange(n, dtype=np.int64), np.full(K + 2, n, dtype=np.int64)
        self.r[:] = bm.reward_op @ self.w            # nothing covered yet
        if bm.pairwise:
            self.ov[:] = bm.overlap_op @ self.w

    def update(self, ids: np.ndarray, sign: int) -> None:
        """Elements ``ids`` (this aircraft's numbering) became covered (``sign = 1``) or uncovered (``-1``)."""
        a = self.a
        self.update_kernel(ids, self.w, float(sign), self.r, self.ov, self.bm.pairwise, a["rew_t_ptr"],
                           a["rew_t_idx"], a["rew_t_val"], a["ov_t_ptr"], a["ov_t_idx"], a["ov_t_val"])

    def value_to_go(self, k: int, v: int):
        """``(V, r)`` for a walk in ``v`` at step ``k``: ``V`` is valid on the nodes it can still reach."""
        bm, a = self.bm, self.a
        self.dp_kernel(self.V, self.r, self.ov, a["alive_pen"], a["node_live"], a["nbr"], a["turn_next"], bm.fixed,
                       bm.n, bm.H, bm.K, k, v, self.cone, self.dist, self.layer_end)
        return self.V, self.r2

    def all_to_go(self):
        """``(V, r)`` at every state from step 1 on (``V[1..K]``): the bound of every root."""
        bm, a = self.bm, self.a
        self.full_kernel(self.V, self.r, self.ov, a["alive_pen"], a["node_live"], a["nbr"], a["turn_next"], bm.fixed,
                         bm.n, bm.H, bm.K, 0, self.all_nodes, self.all_layers)
        return self.V, self.r2


class BranchAndBound(DepthFirstSearch):
    def __init__(self, problem, pairwise: bool = True, time_limit: float | None = None, rel_gap: float = 0.0,
                 dp_incumbent: bool = True, lagrangian_iterations: int | None = None, price_depth: int | None = None, dp_incumbent_depth: int = 4,
                 node_price_depth: int = -1, node_price_iterations: int = 5, compiled: bool | None = None,
                 kept_rewards: bool = True, cone: bool = True, kept_prices: bool = True, beam_width: int = BEAM_WIDTH,
                 greedy_starts: int = GREEDY_STARTS,
                 elementary_labels: int = 0, elementary_words: int = ELEMENTARY_WORDS,
                 elementary_iterations: int = DSSR_ITERATIONS, elementary_ng: int = 0, state_fixing: bool = True,
                 price_bands: bool | None = None, bound: StateBound | None = None) -> None:
        self.p = problem
        # ``bound``: the problem's operators already built (StateBound.with_weights), else built here
        self.bm = StateBound(problem, pairwise) if bound is None else bound
        self.K = problem.K
        self.time_limit = time_limit
        self.rel_gap = rel_gap
        self.dp_incumbent = dp_incumbent
        self.dp_incumbent_depth = dp_incumbent_depth
        self.beam_width = beam_width              # the first incumbent's beam search (:mod:`.beam`); 0: off
        self.greedy_starts = greedy_starts        # the greedy incumbent from that many of the best roots; 0: off
        # the element-memory DP (:mod:`.elementary`) on the root states: labels per state (0: off), words of memory
        # and DSSR rounds; ``elementary_ng`` >= 1: ng-sets of that many lattice moves (0: the whole memory)
        self.elementary = (int(elementary_labels), int(elementary_words), int(elementary_iterations),
                           int(elementary_ng) or None)
        self.elementary_result = None
        # state fixing after the root work (:meth:`_fix_states`); what it kept, once done
        self.state_fixing = bool(state_fixing)
        self.state_fixing_result: dict | None = None
        self._through = None                          # the pairs' ThroughBounds, kept to fix again
        self._fixed_at = NEG                          # the incumbent value fixed against last
        self._refix_pending = False
        self.w = self.bm.w
        # tolerances relative to the map's total mass: the same search on a map of mass 1e-6 as on mass 1
        self.eps = 1e-13 * max(float(self.w.sum()), 1e-300)
        self.counts = np.zeros(self.bm.E, dtype=np.int32)
        self.best_value = NEG
        self.best_path: list[tuple[int, int]] = []
        #: every improving incumbent ``(value, path)`` in the order found (this process's; the last is the best)
        self.improvements: list[tuple[float, list[tuple[int, int]]]] = []
        self.nodes = 0
        self.t0 = time.perf_counter()           # reset by solve(); greedy() may run alone
        self.pending: list[list[float]] = []   # per depth: bounds of siblings not yet finished
        self.lam = self.w.copy()                 # Lagrangian prices (lam = w: the plain pairwise bound)
        if lagrangian_iterations is None:
            # Prices pay off when many root starts and shallow nodes must be pruned (free start:
            # dense-0 K=14, 3053 -> 2522 nodes); from a start state they cost more than they save
            # (272 vs 276 nodes, +65 ms), so they are off there.  100 steps of StepSize's rule, not 40: dense
            # K = 18-20 after node fixing, 4.0-4.6 % root gap against 5.6-6.4 %, 7-25 % faster (K = 14: +15 ms)
            lagrangian_iterations = 100 if problem.start_nodes is None else 0
        self.lagrangian_iterations = lagrangian_iterations
        self.use_prices = lagrangian_iterations > 0
        # the steps k < price_depth whose nodes take the smaller of the plain and the priced bound
        self.price_depth = default_price_depth(problem.K) if price_depth is None else int(price_depth)
        # price bands (:mod:`.bands`): one price vector per band of steps, fitted after the root work; by default
        # from K = BAND_MIN_K on, unless price_depth is given (which sets where the root prices are used)
        if price_bands is None:
            price_bands = problem.K >= BAND_MIN_K and price_depth is None
        self.price_bands = bool(price_bands) and self.use_prices
        self.bands: PriceBands | None = None
        # node prices: subgradient steps at the first waypoints, warm-started from the parent's prices
        self.node_price_depth = node_price_depth
        self.node_price_iterations = node_price_iterations
        # the compiled search (the same nodes as the Python one, without Python per node) unless node prices,
        # which only the Python search has, are asked for
        if compiled is None:
            compiled = self.bm.compiled and node_price_depth < 0
        elif compiled and not (self.bm.compiled and node_price_depth < 0):
            raise ValueError("the compiled search needs numba and no node prices")
        self.compiled = compiled
        self._kernel = None
        self._kernel_options = {"keep": kept_rewards, "cone": cone, "keep_prices": kept_prices}

    # -- coverage bookkeeping -------------------------------------------------------------------------------
    def _add(self, k: int, v: int) -> float:
        idx = self.bm.seen(k, v)
        gain = float(self.w[idx[self.counts[idx] == 0]].sum())
        self.counts[idx] += 1
        return gain

    def _remove(self, k: int, v: int) -> None:
        self.counts[self.bm.seen(k, v)] -= 1

    def _uncovered(self) -> np.ndarray:
        return np.where(self.counts == 0, self.w, 0.0)

    def _priced(self, lam: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """Node prices ``min(lam, u)`` and the constant ``sum max(0, u - lam)`` of the Lagrangian bound (``lam``: the
        root prices unless given)."""
        u = self._uncovered()
        lam = np.minimum(self.lam if lam is None else lam, u)
        return lam, float((u - lam).sum())

    def _tighten_root_prices(self, roots_fn) -> None:
        """Subgradient steps on ``lam`` at the root (Polyak step against the incumbent)."""
        def evaluate(lam):
            self.lam = lam
            lam_u, const = self._priced()
            V, r, ov = self.bm.value_to_go(lam_u, 0 if self.p.start_nodes is not None else 1, overlaps=True)
            roots = roots_fn(V, r, const, best_only=True)
            if not roots:
                raise NoStep
            b, k0, v, h = roots[0]
            # the DP's own maximiser: its pairwise count is the subgradient of the priced bound
            path = self.bm.argmax_walk(V, r, ov, k0, v, h, [(k0, v)] if k0 > 0 else [])
            if path is None:
                return b, None, None
            self._offer(path)
            return b, self.bm.runs(path) - (lam < self.w * (1 - 1e-12)), None

        _, best_lam, _, _ = subgradient(self.lam.copy(), self.w, evaluate, StepSize(), self.lagrangian_iterations,
                                        10 * self.eps, lambda: self.best_value,
                                        lambda b, _best: b - self.best_value <= 10 * self.eps)
        self.lam = best_lam

    def path_value(self, path: list[tuple[int, int]]) -> float:
        return self.bm.path_value(path)

    def _offer(self, path: list[tuple[int, int]], value: float | None = None) -> None:
        value = self.path_value(path) if value is None else value
        if value > self.best_value + 1e-2 * self.eps:
            self.best_value, self.best_path = value, list(path)
            self.improvements.append((value, self.best_path))
            self._publish(value)
            # the Python search fixes states against it before its next node, where the compiled one does
            self._refix_pending = self._through is not None

    # -- incumbents -----------------------------------------------------------------------------------------
    def greedy(self, starts=None) -> list[tuple[int, int]] | None:
        """One-step lookahead from each start: the best marginal gain at each step (kinematics kept)."""
        alive = self.bm.alive
        best_path, best_val = None, NEG
        for k0, v, h in (self._starts() if starts is None else starts):
            path = [(k0, v)] if k0 > 0 else []
            added = [(k0, v)] if k0 > 0 else []
            val = self._add(k0, v) if k0 > 0 else 0.0
            k, ok = k0, True
            while k < self.K:
                options = [(v2, h2) for v2, h2 in self.bm.moves(v, h) if alive[k, v2, h2 if self.bm.fixed else 0]]
                if not options:
                    ok = False
                    break
                gains = [float(self.w[idx[self.counts[idx] == 0]].sum()) for idx in
                         (self.bm.seen(k + 1, v2) for v2, _ in options)]
                j = int(np.argmax(gains))
                v, h = options[j]
                k += 1
                val += self._add(k, v)
                path.append((k, v))
                added.append((k, v))
            for kk, vv in added:
                self._remove(kk, vv)
            if ok and val > best_val:
                best_val, best_path = val, path
            if self._expired():
                break
        return best_path

    def _undominated_starts(self) -> list[tuple[int, int, int]]:
        """The root states of :meth:`_starts` less the dominated free starts.

        A free start at ``k0 >= 2`` is dominated when every first move could have been preceded: prepending a
        waypoint at ``k0 - 1`` keeps the walk feasible and covers a superset, so the search may skip such
        starts without losing the optimum.  (A rotary wing can always hover one step earlier where it may be.)
        """
        starts = list(self._starts())
        if self.p.start_nodes is not None:
            return starts
        nbr = self.p.structure.neighbours
        turn = self.bm.allowed[:6, :6].astype(np.int64)
        dominated = {}
        for k0 in {k for k, _, _ in starts if k >= 2}:
            reach = np.asarray(self.p.reach[k0 - 2], dtype=bool)
            if not self.bm.fixed:
                dominated[k0] = reach
                continue
            # a predecessor u with heading h0 into v (u = v's neighbour opposite h0), then the turn h0 -> h1
            pred = nbr[:, (np.arange(6) + 3) % 6]
            ok = (pred >= 0) & reach[np.maximum(pred, 0)]
            preceded = (ok.astype(np.int64) @ turn) > 0           # [v, h1]: the first move h1 has a predecessor
            dominated[k0] = np.all(preceded | (nbr[:, :6] < 0), axis=1)
        return [s for s in starts if not (s[0] >= 2 and dominated[s[0]][s[1]])]

    def _start_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The undominated root states as arrays ``(k0, v, h)`` (``h`` is 0 for a rotary wing)."""
        starts = self._undominated_starts()
        return tuple(np.array([s[i] for s in starts], dtype=np.int64) for i in range(3))

    def _ranked_roots(self, starts, V, r, const: float = 0.0, limit: int | None = None, finite: bool = True):
        """``(bound + const, k0, v, h)`` of the root states ``starts`` (:meth:`_start_arrays`) from one DP, best
        first, ties as a descending tuple sort; ``finite``: only the roots a walk can leave; ``limit``: the
        first so many."""
        sk, sv, sh = starts
        b = self.bm.root_values(V, r, sk, sv, sh)
        keep = np.flatnonzero(b > NEG) if finite else np.arange(b.size)
        order = keep[np.lexsort((-sh[keep], -sv[keep], -sk[keep], -b[keep]))][:limit]
        return [(float(b[i]) + const, int(sk[i]), int(sv[i]), int(sh[i])) for i in order]

    def _starts(self):
        """(k0, v, h) root states: the start state at step 0, or every free start."""
        if self.p.start_nodes is not None:
            v0 = self.p.start_nodes[1]
            yield 0, v0, (self.p.structure.start[1] if self.bm.fixed else 0)
            return
        h = NO_HEADING if self.bm.fixed else 0
        for k0 in range(1, self.p.structure.latest_start + 1):
            for v in np.flatnonzero(self.bm.alive[k0 - 1, :, h]):
                yield k0, int(v), h

    # -- search ---------------------------------------------------------------------------------------------
    def search_roots(self, roots: list) -> None:
        """Search these roots (all of them, or one a parallel worker took)."""
        if not self.compiled:
            self._expand_list(roots, [], 0.0)
            return
        if self._kernel is None:
            self._kernel = CompiledSearch(self.bm, **self._kernel_options)

        self._kernel.run(self, roots, self.counts, self.w, 0.0, lambda value, walk: self._offer(walk, value),
                         bands=self._bands() if self.use_prices else None,
                         dp_depth=self.dp_incumbent_depth if self.dp_incumbent else -1,
                         on_incumbent=self._refix_states if self._through is not None else None)

    def prepare(self) -> list:
        """The root work: greedy incumbent, root prices, and the roots ``(bound, k0, v, h)``, best first."""
        self.t0 = time.perf_counter()
        starts = self._start_arrays()

        def roots_fn(V, r, const, best_only=False):
            return self._ranked_roots(starts, V, r, const, 1 if best_only else None)

        lam, const = self._priced()
        V, r = self.bm.value_to_go(lam, 0 if self.p.start_nodes is not None else 1)
        plain = roots_fn(V, r, const)
        self.plain_root_bound = plain[0][0] if plain else NEG
        g = self.greedy([(k0, v, h) for _, k0, v, h in plain[:self.greedy_starts]])
        if g:
            self._offer(g)
        b = beam_walk(self, V, r, self.beam_width)     # None without numba
        if b:
            self._offer(b)
        self._tighten_root_prices(roots_fn)
        if self.state_fixing and self.best_path and (self.bm.pairwise or self.K < 2):
            self._fix_states()
            starts = self._start_arrays()             # the root states still alive
        lam, const = self._priced()
        V, r = self.bm.value_to_go(lam, 0 if self.p.start_nodes is not None else 1)
        roots = roots_fn(V, r, const)
        if self.elementary[0] > 0 and roots:
            roots = self._elementary_roots(starts, roots)
        self.root_bound = roots[0][0] if roots else NEG
        if self.price_bands and roots:
            self.bands = fit_price_bands(self, roots)
        return roots

    def _bands(self) -> PriceBands:
        """The price vector of each step's nodes: the fitted bands, or the root prices at ``k < price_depth``."""
        if self.bands is None:
            self.bands = PriceBands.single(self.lam, self.price_depth, self.K)
        return self.bands

    def _fix_states(self) -> None:
        """State fixing: every (step, state) pair through which no walk can beat the incumbent dies.

        A pair's bound is :class:`~.bounds.ThroughBounds`' (the pairwise DP forward into it plus backward out of it,
        the smaller of the plain and the root-priced one); a pair below the incumbent (less ``FIX_TOLERANCE`` of the
        mass) is on no walk better than it, so removing it loses no such walk, and every walk at least as good as the
        incumbent keeps all its pairs.  The search's DPs then run on the pairs left (:meth:`StateBound.with_states`):
        the same nodes, each one cheaper (the compiled DP skips the dead nodes of every step).  A bound reported on
        a time limit stays a bound: what was fixed out is worth less than the incumbent."""
        from .bounds import ThroughBounds

        t0 = time.perf_counter()
        tb = ThroughBounds(self.p, iterations=0, traced_roots=0, rollouts=0, bound=self.bm)
        tb.use_search_root(self)
        alive = int(self.bm.alive.sum())
        self._through, self._fixed_at = tb, self.best_value
        self.bm = self.bm.with_states(tb.keep(self.best_value, FIX_TOLERANCE))
        self._kernel = None
        self.state_fixing_result = {"states_alive": alive, "states_kept": int(self.bm.alive.sum()),
                                    "refixed": 0, "seconds": time.perf_counter() - t0}

    def _refix_states(self, value: float) -> None:
        """State fixing again against a better incumbent ``value``: the same through-state bounds, a higher bar.
        The pairs below it die in place (the compiled search reads the same arrays), between chunks of nodes."""
        if value <= self._fixed_at:
            return
        self._fixed_at = value
        dead = self.bm.alive & ~self._through.keep(value, FIX_TOLERANCE)
        if dead.any():
            died = self.bm.kill_states(dead)
            if self._kernel is not None:
                self._kernel.forget(died)
            self.state_fixing_result["refixed"] += 1
            self.state_fixing_result["states_kept"] = int(self.bm.alive.sum())

    def _elementary_roots(self, starts, roots):
        """Each root's bound capped by the element-memory DP's, re-sorted best first.

        DSSR from an empty memory, priced with the root prices outside the memory and remembered elements at
        their whole weight; labels that cannot beat the incumbent are pruned by their completion bound, so a root
        whose walks are all worth at most the incumbent comes back at the incumbent's value (and is pruned).
        Skipped (the roots as they were) when its labels would not fit in memory."""
        from .elementary import ElementaryBound

        labels, words, iterations, ng = self.elementary
        try:
            eb = ElementaryBound(self.bm, labels=labels, words=words, problem=self.p, ng=ng)
        except MemoryError:
            return roots
        left = None if self.time_limit is None else max(self.time_limit - (time.perf_counter() - self.t0), 0.0) / 2
        lb = self.best_value if self.best_value > NEG else None
        prices = self.lam if self.use_prices else self.w
        res = eb.dssr(self.w, prices, starts, iterations=iterations, time_limit=left, target=lb, full_price=True,
                      lb=lb)
        self.elementary_result = res
        cap = {(int(k), int(v), int(h)): float(b) for k, v, h, b in zip(*starts, res.root_values)}
        capped = [(min(b, cap.get((k, v, h if self.bm.fixed else 0), b)), k, v, h) for b, k, v, h in roots]
        capped.sort(key=lambda c: (-c[0], -c[1], -c[2], -c[3]))
        return capped

    def _expand_list(self, children, path, value):
        level = [c[0] for c in children]
        self.pending.append(level)
        try:
            for i, (b, k, v, h) in enumerate(children):
                if b <= self._threshold():
                    break
                if self._expired():
                    raise SearchTimeout
                gain = self._add(k, v) if k > 0 else 0.0
                path.append((k, v))
                self._node(path, value + gain, k, v, h, b)
                path.pop()
                if k > 0:
                    self._remove(k, v)
                level[i] = NEG
            level.clear()
        finally:
            if not level:
                self.pending.pop()

    def _node(self, path, value, k, v, h, cap=np.inf):
        """A node (its bound ``cap``, from its parent: no child's bound needs to exceed it)."""
        if self._refix_pending:
            self._refix_pending = False
            self._refix_states(self.best_value)
        self.nodes += 1
        walk = [p for p in path if p[0] > 0]
        if k == self.K:
            self._offer(walk, value)
            return
        u = self._uncovered()
        V, r = self.bm.value_to_go(u, k + 1)          # plain pairwise bound (lam = u)
        if self.dp_incumbent and len(walk) <= self.dp_incumbent_depth:
            # the incumbent heuristic: the DP followed without the moves' overlaps (``ov=None``), as the compiled
            # search's ``_dp_incumbent`` does
            dp = self.bm.argmax_walk(V, r, None, k, v, h, walk)
            if dp is not None:
                self._offer(dp)
        saved_lam = None
        if len(walk) <= self.node_price_depth and self.node_price_iterations > 0:
            b, lam, pre = self._node_prices(value, k, v, h, u)
            if b <= self._threshold():
                return
            saved_lam, self.lam = self.lam, lam
            Vl, rl, const = pre
            priced = True
        else:
            lam_k = self._bands().lam_at(k) if self.use_prices else None
            priced = lam_k is not None
            if priced:
                lam, const = self._priced(lam_k)
                Vl, rl = self.bm.value_to_go(lam, k + 1)
        try:
            self._children(path, value, k, v, h, V, r, Vl if priced else None, rl if priced else None,
                           const if priced else 0.0, cap)
        finally:
            if saved_lam is not None:
                self.lam = saved_lam

    def _node_prices(self, value, k, v, h, u):
        """Subgradient steps on the prices for this node's subtree, from the inherited ones: for any
        ``0 <= lam <= u`` the subtree is worth at most ``value + sum(u - lam)`` plus the longest path priced with
        ``lam``.  Returns the smallest such bound, its prices and ``(V, r, constant)`` for the children."""
        hs = h if self.bm.fixed else 0
        lam0 = np.minimum(self.lam, u)
        live = u > 0

        def evaluate(lam):
            V, r, ov = self.bm.value_to_go(lam, k + 1, overlaps=True)
            own = V[k][v, hs]
            if own == NEG:
                raise NoStep
            const = float((u - lam).sum())
            # the DP's own maximiser from the node: its pairwise count is the subgradient
            rest = self.bm.argmax_walk(V, r, ov, k, v, h)
            if rest is None:
                return value + const + own, None, (V, r, const)
            g = self.bm.runs(rest) - (lam < u * (1 - 1e-12))
            g[~live] = 0.0
            return value + const + own, g, (V, r, const)

        best_b, best_lam, best_pre, no_walk = subgradient(
            lam0, u, evaluate, StepSize.rule(NODE_PRICE_RULE), self.node_price_iterations, 10 * self.eps,
            lambda: self.best_value, lambda b, _best: b <= self._threshold())
        return (NEG, lam0, None) if no_walk and best_pre is None else (best_b, best_lam, best_pre)

    def _children(self, path, value, k, v, h, V, r, Vl, rl, const, cap=np.inf):
        priced = Vl is not None
        children = []
        for v2, h2 in self.bm.moves(v, h):
            hs = h2 if self.bm.fixed else 0
            cont = V[k + 1][v2, hs]
            if cont > NEG:
                b = min(cap, value + r[k, v2] + cont)
                if priced:
                    b = min(b, value + const + rl[k, v2] + Vl[k + 1][v2, hs])
                children.append((b, k + 1, v2, h2))
        children.sort(reverse=True)
        self._expand_list(children, path, value)


def greedy_walk(problem):
    """A feasible walk by one-step lookahead from the best-bounded starts (a MIP start; the APF-free baseline)."""
    solver = BranchAndBound(problem, lagrangian_iterations=0)
    V, r = solver.bm.value_to_go(solver._uncovered(), 0 if problem.start_nodes is not None else 1)
    best = solver._ranked_roots(solver._start_arrays(), V, r, limit=GREEDY_STARTS, finite=False)
    path = solver.greedy([(k0, v, h) for _, k0, v, h in best])
    if not path:
        return None
    return make_walk(problem, [k for k, _ in path], [v for _, v in path])


#: Node fixing pays only on large graphs (the through-state bounds cost about 1 ms per 10 nodes and step).
FIX_NODES_ABOVE = 100


def fix_nodes(problem):
    """Bound-based node fixing before the search: drop every model node that lies on no walk whose bound
    reaches the incumbent of :class:`ThroughBounds` (exact: the optimum's nodes all survive)."""
    if problem.n < FIX_NODES_ABOVE:
        return problem, {}
    from .bounds import ThroughBounds

    t0 = time.perf_counter()
    tb = ThroughBounds(problem, iterations=0)
    keep = tb.keep(tb.walk_value).any(axis=(0, 2))
    if keep.sum() > 0.8 * problem.n:
        return problem, {"fixing_seconds": time.perf_counter() - t0}
    return problem.restricted(keep), {"fixing_seconds": time.perf_counter() - t0}


@dataclass
class SearchRun:
    """One run of :func:`search_problem`: the problem as given (``full``) and as searched (``problem``, after node
    fixing), the search itself, how it ended, and its times (``build_seconds``: node fixing and set-up)."""

    full: object
    problem: object
    solver: BranchAndBound
    finished: bool
    bound: float
    fixing: dict
    build_seconds: float
    solve_seconds: float

    @property
    def found(self) -> bool:
        return bool(self.solver.best_path)

    @property
    def upper_bound(self) -> float:
        """A proved bound on the best walk's value (:meth:`~.parallel.DepthFirstSearch.proved_bound`)."""
        return self.solver.proved_bound(self.finished, self.found, self.bound)


def search_problem(problem, time_limit: float | None = None, rel_gap: float = 0.0, threads: int = 1,
                   fix: bool = True, **options) -> SearchRun:
    """What ``bnb`` runs on one aircraft's problem: node fixing (:func:`fix_nodes`; ``fix=False``: none, as a
    pricing search that explores a handful of nodes wants), then :class:`BranchAndBound` (``options``: its keyword
    arguments, ``bound`` only without fixing) on ``threads`` processes.  ``time_limit`` bounds the two together."""
    t0 = time.perf_counter()
    if fix and options.get("bound") is not None:
        raise ValueError("a bound built for the problem does not fit the problem node fixing leaves")
    full, problem, fixing = (problem, *fix_nodes(problem)) if fix else (problem, problem, {})
    # the limit bounds the whole solve: node fixing's time comes off the search's
    limit = None if time_limit is None else max(time_limit - (time.perf_counter() - t0), MIN_SOLVER_SECONDS)
    solver = BranchAndBound(problem, time_limit=limit, rel_gap=rel_gap, **options)
    t1 = time.perf_counter()
    finished, bound = solver.solve(threads)
    t2 = time.perf_counter()
    return SearchRun(full, problem, solver, finished, bound, fixing, t1 - t0, t2 - t1)
