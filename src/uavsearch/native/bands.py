"""Price bands: one Lagrangian price vector per band of steps, fitted on the nodes the search will meet there.

bnb's priced bound at a node in ``v`` at step ``k`` with prefix value ``value`` and uncovered weights ``u`` is, for
*any* prices ``lam``,

    B_k(lam) = value + sum_e (u_e - min(lam_e, u_e)) + (the pairwise longest path from the node, priced min(lam, u)),

so a node may take any price vector, and nodes at different steps may take different ones.  The root prices
(:meth:`~.search.BranchAndBound._tighten_root_prices`) minimise the *root's* bound over whole walks: below the root
they are a poor fit (near the leaves worse than no prices at all, which is why the search stopped pricing there,
``default_price_depth``).  A node's own best prices (node prices, ``node_price_depth``) are a good fit but cost a
subgradient run per node.  Price bands are in between: the steps ``1..K - 2`` are cut into bands of
``BAND_STEPS`` steps, and each band gets one price vector, fitted by the package's subgradient method
(:func:`~.bounds.subgradient`) to the *sample* of nodes the search will meet in it.

* **Samples.** Random dives down the search tree from the root states (:func:`~.kernels.dives`): from a random root,
  a random child among those whose bound (the search's own: plain, and root-priced at the root-priced steps)
  beats the incumbent, until none does.  Every node such a dive passes is a node the search visits unless a better
  incumbent prunes it first.
* **Fit.** For a band's samples ``S``, minimise ``sum_{s in S} max(0, B_s(lam) - z)`` over ``0 <= lam <= w``, ``z``
  a little below the incumbent (``BAND_AIM_BELOW`` of it): the nodes already pruned are left alone, the others are
  pushed below ``z``.  Its subgradient is the
  sum of the samples' own (the pairwise count of each one's priced maximiser, less one, at its uncovered elements
  priced below their weight; :func:`~.kernels.band_eval`).  Polyak steps toward 0 from the root prices.
* **Use.** A band's prices are used (the search's bound there is the smaller of the plain and the band-priced one)
  when, on its samples, they cut the excess of the plain bound above ``z``, ``sum max(0, plain - z)``, by at least
  ``BAND_MIN_GAIN``; else the band's nodes take the plain bound alone.

Exact whatever the fit: every price vector gives a valid bound (tests: enumeration on every conformance case).  It
changes which nodes are pruned, never what is proved.  The decision and the measurements are in docs/solvers.md
("Price bands") and docs/decisions.md.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field

import numpy as np

from ..defaults import (BAND_AIM_BELOW, BAND_DIVES, BAND_ITERATIONS, BAND_MIN_GAIN, BAND_ROUNDS, BAND_SAMPLES,
                        BAND_STEPS, BAND_TIME_SHARE)
from .parallel import fork_map

NEG = -np.inf


@dataclass
class PriceBands:
    """``lams[b]``: band ``b``'s prices (one per element); ``band_of[k]``: the band of the nodes at step ``k``
    (``-1``: the plain bound alone); ``record``: what the fit did (the result's ``extra.price_bands``)."""

    lams: np.ndarray
    band_of: np.ndarray
    record: dict = field(default_factory=dict)

    @classmethod
    def single(cls, lam: np.ndarray, price_depth: int, K: int) -> PriceBands:
        """The search without bands: the root prices ``lam`` at the steps ``k < price_depth``."""
        band_of = np.where(np.arange(K + 1) < price_depth, 0, -1).astype(np.int64)
        return cls(np.ascontiguousarray(np.atleast_2d(lam), dtype=np.float64), band_of)

    def first_rows(self, n: int, H: int) -> np.ndarray:
        """``(2, B)`` int64: the first reward row (``k n``) and overlap row (``k n H``) the nodes of each band read,
        ``k`` the band's first step (the search keeps a band's priced rewards from there on, :func:`~.kernels._count`)."""
        B, K = self.lams.shape[0], self.band_of.size - 1
        first = np.full(B, K, dtype=np.int64)
        for k in range(K, -1, -1):
            if self.band_of[k] >= 0:
                first[self.band_of[k]] = k
        return np.ascontiguousarray(np.vstack([first * n, first * n * H]))

    def lam_at(self, k: int) -> np.ndarray | None:
        """The prices of the nodes at step ``k`` (``None``: the plain bound alone)."""
        b = int(self.band_of[k])
        return None if b < 0 else self.lams[b]


class _Kernels:
    """The search's operators and buffers for the dives and the fit (one aircraft, after state fixing)."""

    def __init__(self, bm) -> None:
        from .kernels import search_inputs

        self.bm = bm
        self.moves, self.ops = search_inputs(bm)
        K, n, H, E = bm.K, bm.n, bm.H, bm.E
        self.V, self.Vl = np.full((K + 1, n, bm.Hs), NEG), np.full((K + 1, n, bm.Hs), NEG)
        self.cone = np.zeros(n, dtype=np.int64)
        self.dist = np.full(n, -1, dtype=np.int64)
        self.layer_end = np.zeros(K + 2, dtype=np.int64)
        self.counts = np.zeros(E, dtype=np.int32)
        self.mark = np.zeros(E, dtype=np.bool_)
        self.lu = np.zeros(E)
        self.rl = np.zeros(K * n)
        self.ovl = np.zeros(max(K - 1, 1) * n * H)
        self.g = np.zeros(E)

    def dives(self, roots, bands: PriceBands | None, target: float, ndives: int, seed: int):
        """The samples of :func:`~.kernels.dives` from ``roots`` (``(bound, k0, v, h)``), pruned against
        ``target`` with the search's own bound under ``bands`` (``None``: the plain bound alone)."""
        from .kernels import compiled

        bm, K = self.bm, self.bm.K
        w = bm.w
        use_prices = bands is not None and bool((bands.band_of >= 0).any())
        if not use_prices:
            bands = PriceBands.single(w, 0, K)
        lamw = np.minimum(bands.lams, w[None, :])
        u = w.copy()
        r = np.ascontiguousarray(bm.reward_op @ w)
        ov = np.ascontiguousarray(bm.overlap_op @ w) if bm.pairwise else np.zeros(max(K - 1, 1) * bm.n * bm.H)
        rl = np.ascontiguousarray((bm.reward_op @ lamw.T).T)
        ovl = np.ascontiguousarray((bm.overlap_op @ lamw.T).T) if bm.pairwise else np.zeros((lamw.shape[0], ov.size))
        pconst = (w[None, :] - lamw).sum(axis=1)
        rk = np.array([c[1] for c in roots], dtype=np.int64)
        rv = np.array([c[2] for c in roots], dtype=np.int64)
        rh = np.array([c[3] if bm.fixed else 0 for c in roots], dtype=np.int64)
        cap = ndives * max(K - 1, 1)
        out = (np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int64),
               np.zeros(cap, dtype=np.int64), np.zeros(cap), np.full((cap, K + 1), -1, dtype=np.int64))
        ns = compiled("dives")(self.moves, self.ops, w, lamw, rl, ovl, pconst, bands.first_rows(bm.n, bm.H),
                               bands.band_of, use_prices, rk, rv, rh,
                               float(target), int(ndives), int(seed), self.counts, u, r, ov, self.V, self.Vl, self.cone,
                               self.dist, self.layer_end, *out)
        return tuple(a[:ns] for a in out)

    def evaluate(self, lam, samples, target: float):
        """``(hinge sum, its subgradient, each sample's bound)`` at the prices ``lam`` (:func:`~.kernels.band_eval`)."""
        from .kernels import compiled

        bm = self.bm
        w = bm.w
        lamw = np.minimum(lam, w)
        self.rl[:] = bm.reward_op @ lamw
        if bm.pairwise:
            self.ovl[:] = bm.overlap_op @ lamw
        bounds = np.empty(samples[1].size)
        total = compiled("band_eval")(self.moves, self.ops, w, lamw, *samples, float(target), self.counts, self.mark,
                                      self.lu, float((w - lamw).sum()), self.rl, self.ovl, self.Vl, self.cone,
                                      self.dist, self.layer_end, self.g, bounds)
        return float(total), self.g.copy(), bounds


def _hinge(bounds: np.ndarray, target: float) -> float:
    return float(np.maximum(bounds - target, 0.0).sum())


def _fit_band(kern, job, thr: float, aim: float, iterations: int, deadline: float):
    """One band's fit (see the module) from its samples and first prices: ``(the plain bound's excess over the
    incumbent, the excess with the fitted prices where they are smaller, the fitted prices)``; ``None`` prices
    when the plain bound has no excess there."""
    from .bounds import NoStep, StepSize, subgradient

    _, smp, lam0 = job
    bm = kern.bm
    plain = kern.evaluate(bm.w, smp, thr)[2]
    base = _hinge(plain, thr)
    if base <= 0.0:
        return base, 0.0, None

    def evaluate(lam):
        if time.perf_counter() > deadline:
            raise NoStep
        total, g, _ = kern.evaluate(lam, smp, aim)
        return total, g, None

    _, lam_b, _, _ = subgradient(lam0.copy(), bm.w, evaluate, StepSize(), iterations, 1e-15 * base, lambda: 0.0)
    fitted = kern.evaluate(lam_b, smp, thr)[2]
    return base, _hinge(np.minimum(plain, fitted), thr), lam_b


def fit_price_bands(search, roots, steps: int = BAND_STEPS, dives: int = BAND_DIVES, samples: int = BAND_SAMPLES,
                    iterations: int = BAND_ITERATIONS, min_gain: float = BAND_MIN_GAIN, rounds: int = BAND_ROUNDS,
                    seed: int = 0) -> PriceBands | None:
    """Price bands for a :class:`~.search.BranchAndBound` ``search`` after its root work (root prices, incumbent,
    state fixing), from its ranked ``roots`` (see the module); ``None`` when nothing is to be fitted (no incumbent,
    no prices, no root above the incumbent).  Each of ``rounds`` rounds dives under the bands of the round before
    (the first under the search's root prices at ``k < price_depth``) and fits each band from its prices there.
    Deterministic for a given ``seed``, on one process or two (``search.workers``); under the search's time limit
    it stops after ``BAND_TIME_SHARE`` of it, with the bands fitted by then."""

    bm, K = search.bm, search.K
    target = search.best_value
    if not search.use_prices or target == NEG or K < 3:
        return None
    thr = target + search.eps
    # the fit aims a little below the incumbent: the bounds it lowers then gather there, clear of the pruning
    # threshold, where rounding would decide (the compiled and the Python search must prune the same nodes)
    aim = target - BAND_AIM_BELOW * abs(target)
    live = [c for c in roots if c[0] > thr]
    if not live:
        return None
    t0 = time.perf_counter()
    deadline = np.inf if search.time_limit is None else t0 + BAND_TIME_SHARE * search.time_limit
    kern = _Kernels(bm)
    rng = np.random.default_rng(seed)
    root_lam = np.minimum(search.lam, bm.w)
    bands = PriceBands.single(root_lam, search.price_depth, K)
    record = {"samples": 0, "dives": 0, "iterations": int(iterations), "rounds": 0}
    for rnd in range(rounds):
        if time.perf_counter() > deadline:
            break
        s_k0, s_k, s_v, s_h, s_val, s_path = kern.dives(live, bands, thr, dives, seed + rnd)
        record["samples"] += int(s_k.size)
        record["dives"] += int(dives)
        # band 0: the root prices, kept (as without bands) at the steps k < price_depth no dive reached
        lams, band_of, record_bands = [root_lam], np.full(K + 1, -1, dtype=np.int64), []
        unsampled = np.zeros(K + 1, dtype=bool)
        k_first = int(s_k.min()) if s_k.size else 1          # 1 for free starts, 0 from a start state
        unsampled[k_first:K - 1] = True
        jobs = []
        for first in range(k_first, K - 1, steps):
            last = min(first + steps - 1, K - 2)
            idx = np.flatnonzero((s_k >= first) & (s_k <= last))
            entry = {"steps": [first, last], "samples": int(idx.size), "used": False}
            record_bands.append(entry)
            start = bands.lam_at(first)
            if idx.size == 0 or time.perf_counter() > deadline:
                if rnd > 0 and start is not None:             # the earlier round's band stays as it was
                    unsampled[first:last + 1] = False
                    band_of[first:last + 1] = len(lams)
                    lams.append(start)
                    entry["used"] = True
                continue
            unsampled[first:last + 1] = False
            if idx.size > samples:
                idx = np.sort(rng.choice(idx, samples, replace=False))
            smp = (s_k0[idx], s_k[idx], s_v[idx], s_h[idx], s_val[idx], np.ascontiguousarray(s_path[idx]))
            jobs.append((entry, smp, root_lam if start is None else start))
        fit = functools.partial(_fit_band, kern, thr=thr, aim=aim, iterations=iterations, deadline=deadline)
        for (entry, _, _), (base, excess, lam_b) in zip(jobs, fork_map(fit, jobs, search.workers)):
            entry["plain_excess"] = base
            if lam_b is None:
                continue
            entry["band_excess"] = excess
            if excess <= (1.0 - min_gain) * base:
                entry["used"] = True
                first, last = entry["steps"]
                band_of[first:last + 1] = len(lams)
                lams.append(lam_b)
        band_of[unsampled & (np.arange(K + 1) < search.price_depth)] = 0
        # only the bands some step uses are kept (each costs the search an update of its rewards per covered
        # element)
        used = np.unique(band_of[band_of >= 0])
        lams = [lams[b] for b in used] or [root_lam]
        band_of = np.where(band_of >= 0, np.searchsorted(used, np.maximum(band_of, 0)), -1).astype(np.int64)
        bands = PriceBands(np.ascontiguousarray(np.array(lams)), band_of)
        record["bands"] = record_bands
        record["rounds"] = rnd + 1
    record["seconds"] = time.perf_counter() - t0
    bands.record = record
    return bands


__all__ = ["PriceBands", "fit_price_bands"]
