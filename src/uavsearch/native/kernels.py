"""The branch and bound's depth-first search as one compiled loop (numba); :class:`~uavsearch.native.search.CompiledSearch` drives it.

The same search as the Python one of :class:`~uavsearch.solvers.bnb.BranchAndBound` (its ``_expand_list``,
``_node`` and ``_children``), node for node, without Python per node:

* a node's bound is the pairwise-overlap longest path of :class:`~uavsearch.native.bounds.StateBound`
  on the uncovered weights ``u`` (``value + r[k, v'] + V[k+1](v', h')`` for each child), capped by its
  parent's bound, and at steps ``k`` with a price band ``b = band[k] >= 0`` also the priced one
  ``value + sum(u - min(lam_b, u)) + r_lam_b[k, v'] + V_lam_b[k+1](v', h')`` (:mod:`uavsearch.native.bands`: one
  price vector ``lam_b`` per band of steps; by default the root prices at ``k < price_depth``);
* the rewards ``r`` and overlaps ``ov`` of ``u`` are kept up to date as waypoints cover and give back
  elements (:func:`_count`, through the operators' columns; the driver recomputes them exactly between
  chunks), and the DP runs from ``K`` back to ``k + 1`` only on the cone of nodes within ``j`` moves of the
  node's ``v`` at step ``k + j`` (:func:`_cone`), all a walk from it can reach (``keep=False`` and
  ``use_cone=False`` switch both off, for the ablation);
* children are searched best bound first (ties: larger node, then larger heading, as Python's tuple sort);
* at walks of at most ``dp_depth`` waypoints the DP's argmax walk is evaluated exactly and offered;
* ``forbid[k, v]`` removes waypoints (a team's separation: a node another aircraft holds at that step).

The DFS stack lives in arrays the caller owns, so the loop stops after ``budget`` nodes, or after the node that
found a better walk, and resumes where it stopped: the caller checks the clock and the shared incumbent between
calls, and fixes states against a better incumbent before the next node (as the Python search does).  ``stats``:
nodes, stack pointer, done flag, best walk length, improved flag.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..defaults import HEADING_SLOTS
from .jit import load


#: The search's inputs by role, as named tuples (a swapped pair of arrays cannot pass silently):
#: the moves of the state graph, the operators (who sees what, rewards and overlaps, and their transposes), the
#: settings of this run, the scratch buffers of the DP and the kept rewards, and the stack the driver owns.
Moves = namedtuple("Moves", "K n H fixed nbr allowed turn_next alive_pen node_live")
Operators = namedtuple("Operators", "seen_ptr seen_idx rew_ptr rew_idx rew_val ov_ptr ov_idx ov_val use_ov "
                                    "rew_t_ptr rew_t_idx rew_t_val ov_t_ptr ov_t_idx ov_t_val")
Settings = namedtuple("Settings", "w lam use_prices band dp_depth forbid use_forbid keep use_cone rel_gap eps "
                                  "keep_prices")
Scratch = namedtuple("Scratch", "counts mark V Vl r rl ov ovl u lamu lamw pconst row0 cone dist layer_end")
Stack = namedtuple("Stack", "roots_b roots_k roots_v roots_h lev_b lev_v lev_h lev_n lev_i node_k node_v node_h "
                            "node_val best best_k best_v stats")


def search_inputs(bm) -> tuple:
    """``(Moves, Operators)`` of a :class:`~uavsearch.native.bounds.StateBound`'s kernel arrays: what the search, the
    dives and the fit read."""
    a = bm.kernel_arrays()
    moves = Moves(bm.K, bm.n, bm.H, bm.fixed, a["nbr"], a["allowed"], a["turn_next"], a["alive_pen"], a["node_live"])
    ops = Operators(a["seen_ptr"], a["seen_idx"], a["rew_ptr"], a["rew_idx"], a["rew_val"], a["ov_ptr"], a["ov_idx"],
                    a["ov_val"], bm.pairwise, a["rew_t_ptr"], a["rew_t_idx"], a["rew_t_val"], a["ov_t_ptr"],
                    a["ov_t_idx"], a["ov_t_val"])
    return moves, ops


def dfs(moves, ops, settings, scratch, stack, budget):
    """``budget`` more nodes of the search (see the module); every array is read or written in place."""
    K, n, H, fixed, nbr, allowed, turn_next, alive_pen, node_live = moves
    (seen_ptr, seen_idx, rew_ptr, rew_idx, rew_val, ov_ptr, ov_idx, ov_val, use_ov,
     rew_t_ptr, rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val) = ops
    w, lam, use_prices, band, dp_depth, forbid, use_forbid, keep, use_cone, rel_gap, eps, keep_prices = settings
    counts, mark, V, Vl, r, rl, ov, ovl, u, lamu, lamw, pconst, row0, cone, dist, layer_end = scratch
    (roots_b, roots_k, roots_v, roots_h, lev_b, lev_v, lev_h, lev_n, lev_i, node_k, node_v, node_h, node_val,
     best, best_k, best_v, stats) = stack
    NEGINF = -np.inf
    E = w.shape[0]
    nroots = roots_b.shape[0]
    kid_b = np.empty(H)
    kid_v = np.empty(H, dtype=np.int64)
    kid_h = np.empty(H, dtype=np.int64)
    sp = stats[1]
    done_here = 0
    while True:
        thr = _threshold(best[0], rel_gap, eps)
        i = lev_i[sp]
        if sp == 0:
            cnt = nroots
            b = roots_b[i] if i < cnt else NEGINF
        else:
            cnt = lev_n[sp]
            b = lev_b[sp, i] if i < cnt else NEGINF
        if i >= cnt or b <= thr:
            # the level is finished: back to the node that owns it
            if sp == 0:
                stats[2] = 1
                stats[1] = 0
                return
            k = node_k[sp]
            if k > 0:
                p = (k - 1) * n + node_v[sp]
                _count(seen_ptr, seen_idx, p, counts, u, w, r, ov, use_ov, keep, rew_t_ptr, rew_t_idx, rew_t_val,
                       ov_t_ptr, ov_t_idx, ov_t_val, -1.0, keep_prices, lamw, rl, ovl, pconst, row0)
            sp -= 1
            lev_i[sp] += 1
            continue
        if done_here >= budget:
            stats[1] = sp
            return
        if sp == 0:
            k = roots_k[i]
            v = roots_v[i]
            h = roots_h[i]
        else:
            k = node_k[sp] + 1
            v = lev_v[sp, i]
            h = lev_h[sp, i]
        gain = 0.0
        if k > 0:
            gain = _count(seen_ptr, seen_idx, (k - 1) * n + v, counts, u, w, r, ov, use_ov, keep, rew_t_ptr,
                          rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val, 1.0, keep_prices, lamw, rl, ovl, pconst, row0)
        value = node_val[sp] + gain
        d = sp + 1
        node_k[d] = k
        node_v[d] = v
        node_h[d] = h
        node_val[d] = value
        stats[0] += 1
        done_here += 1
        if k == K:
            if value > best[0] + 1e-2 * eps:
                best[0] = value
                stats[3] = _walk_of(node_k, node_v, d, best_k, best_v)
                stats[4] = 1
            _count(seen_ptr, seen_idx, (k - 1) * n + v, counts, u, w, r, ov, use_ov, keep, rew_t_ptr, rew_t_idx,
                   rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val, -1.0, keep_prices, lamw, rl, ovl, pconst, row0)
            lev_i[sp] += 1
            if stats[4]:                 # a better walk: back to the driver before the next node
                stats[1] = sp
                return
            continue
        # -- the node's bound: the backward DP on the rewards and overlaps of the uncovered weights (kept up
        # to date element by element), only on the cone of nodes the walk can still reach (within j moves of v
        # at step k + j).  At steps with a price band a child's bound is the smaller of the plain and the priced
        # one; the priced DP runs first there, and the plain one only when a child survives it (or the DP-walk
        # incumbent needs it): a child no bound keeps is pruned whatever the other says.
        if use_cone:
            _cone(nbr, v, K - k, cone, dist, layer_end)
        walk_len = d - 1 if node_k[1] == 0 else d
        bi = band[k] if use_prices else -1     # the price band of the node's step (-1: the plain bound alone)
        priced = bi >= 0
        nc = _children_of(nbr, allowed, fixed, k, v, h, b, forbid, use_forbid, kid_b, kid_v, kid_h)
        alive = True
        if priced:
            rlb, ovlb = rl[bi], ovl[bi]
            if keep_prices:
                const = pconst[bi]
            else:
                const = 0.0
                for e in range(E):
                    le = lam[bi, e] if lam[bi, e] < u[e] else u[e]
                    lamu[e] = le
                    const += u[e] - le
                _cone_rows(rew_ptr, rew_idx, rew_val, lamu, rlb, cone, layer_end, k, K, n, H, use_ov,
                           ov_ptr, ov_idx, ov_val, ovlb)
            _dp(Vl, rlb, ovlb, alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, cone, layer_end)
            alive = _lower(kid_b, kid_v, kid_h, nc, value + const, rlb, Vl, k, n, _threshold(best[0], rel_gap, eps))
        if alive or walk_len <= dp_depth:
            if not keep:
                # (ablation) the rewards and overlaps multiplied out at every node instead
                _cone_rows(rew_ptr, rew_idx, rew_val, u, r, cone, layer_end, k, K, n, H, use_ov, ov_ptr, ov_idx,
                           ov_val, ov)
            _dp(V, r, ov, alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, cone, layer_end)
            if walk_len <= dp_depth:
                _dp_incumbent(V, r, nbr, allowed, fixed, n, H, K, k, v, h, d, node_k, node_v, alive_pen,
                              seen_ptr, seen_idx, w, mark, best, best_k, best_v, stats, eps)
            _lower(kid_b, kid_v, kid_h, nc, value, r, V, k, n, NEGINF)
        # children without a walk to K (a bound of -inf) are not children
        m = 0
        for c in range(nc):
            if kid_b[c] != NEGINF:
                kid_b[m], kid_v[m], kid_h[m] = kid_b[c], kid_v[c], kid_h[c]
                m += 1
        nc = m
        for c in range(nc):
            bb, v2, h2 = kid_b[c], kid_v[c], kid_h[c]
            # insertion, descending by (bound, node, heading)
            pos = c
            while pos > 0:
                ob, ov2, oh2 = lev_b[d, pos - 1], lev_v[d, pos - 1], lev_h[d, pos - 1]
                if ob > bb or (ob == bb and (ov2 > v2 or (ov2 == v2 and oh2 > h2))):
                    break
                lev_b[d, pos] = ob
                lev_v[d, pos] = ov2
                lev_h[d, pos] = oh2
                pos -= 1
            lev_b[d, pos] = bb
            lev_v[d, pos] = v2
            lev_h[d, pos] = h2
        lev_n[d] = nc
        lev_i[d] = 0
        sp = d
        if stats[4]:                     # the DP walk was better: back to the driver before the next node
            stats[1] = sp
            return


def _threshold(best, rel_gap, eps):
    """What a bound must beat to be searched: the incumbent ``best`` raised by the relative gap and ``eps``."""
    return -np.inf if best == -np.inf else best + rel_gap * abs(best) + eps


def _lower(kid_b, kid_v, kid_h, nc, base, r, V, k, n, thr):
    """Each child's bound ``kid_b`` lowered to ``base + r[k, v'] + V[k + 1](v', h')`` where that is smaller (one DP's
    bound of the children of a node at step ``k``); whether a child's bound still beats ``thr``."""
    alive = False
    for c in range(nc):
        bb = base + r[k * n + kid_v[c]] + V[k + 1, kid_v[c], kid_h[c]]
        if bb < kid_b[c]:
            kid_b[c] = bb
        alive = alive or kid_b[c] > thr
    return alive


def _next_node(nbr, allowed, fixed, v, hin, slot):
    """The node the move out of ``v`` through ``slot`` reaches, or -1 (no neighbour, or a turn the rule forbids)."""
    if fixed and not allowed[hin, slot]:
        return -1
    return nbr[v, slot]


def _children_of(nbr, allowed, fixed, k, v, h, cap, forbid, use_forbid, kid_b, kid_v, kid_h):
    """The children of a node in state ``(v, h)`` at step ``k`` (the moves the turn rule allows, less the waypoints
    ``forbid[k + 1, v']`` with ``use_forbid``) into ``kid_v, kid_h``, each with the bound ``cap`` to be lowered;
    returns how many."""
    hin = h if fixed else 0
    nc = 0
    for slot in range(nbr.shape[1]):
        v2 = _next_node(nbr, allowed, fixed, v, hin, slot)
        if v2 < 0 or (use_forbid and forbid[k + 1, v2]):
            continue
        kid_b[nc] = cap
        kid_v[nc] = v2
        kid_h[nc] = slot if fixed else 0
        nc += 1
    return nc


def _best_move(V, r, ov, base, nbr, allowed, fixed, n, H, k, v, h):
    """The DP's best move out of state ``(v, h)`` at step ``k``: ``(value, v', h')`` maximising ``r[k n + v'] +
    V[k + 1, v', h']`` less ``ov[base + slot]`` when ``base >= 0`` (``v' = -1``: no move); ties keep the first slot."""
    best, bv, bh = -np.inf, -1, -1
    hin = h if fixed else 0
    for slot in range(H):
        v2 = _next_node(nbr, allowed, fixed, v, hin, slot)
        if v2 < 0:
            continue
        h2 = slot if fixed else 0
        val = V[k + 1, v2, h2]
        if val == -np.inf:
            continue
        val += r[k * n + v2]
        if base >= 0:
            val -= ov[base + slot]
        if val > best:
            best, bv, bh = val, v2, h2
    return best, bv, bh


def _walk_of(node_k, node_v, d, out_k, out_v):
    """The walk of the stack's nodes ``1..d`` (step-0 start states left out) into ``out_k, out_v``; its length."""
    m = 0
    for dd in range(1, d + 1):
        if node_k[dd] > 0:
            out_k[m] = node_k[dd]
            out_v[m] = node_v[dd]
            m += 1
    return m


def _count(seen_ptr, seen_idx, p, counts, u, w, r, ov, use_ov, keep, rew_t_ptr, rew_t_idx, rew_t_val,
           ov_t_ptr, ov_t_idx, ov_t_val, sign, keep_prices, lamw, rl, ovl, pconst, row0):
    """Count (``sign = 1``) or take back (``-1``) the sightings of waypoint ``p``; an element that becomes covered
    (uncovered) leaves (re-enters) ``u`` and the rewards ``r`` and overlaps ``ov`` it contributes to, and with
    ``keep_prices`` its price ``lamw[b] = min(lam[b], w)`` in every price band ``b`` leaves (re-enters) that band's
    priced ``rl[b]``, ``ovl[b]`` and its ``w - lamw[b]`` the band's constant ``pconst[b]``, at the reward rows from
    ``row0[0, b]`` and the overlap rows from ``row0[1, b]`` on (the rows of the steps after the band's first: all
    its nodes read; the others are recomputed between chunks).  Returns the mass newly covered."""
    gain = 0.0
    for q in range(seen_ptr[p], seen_ptr[p + 1]):
        e = seen_idx[q]
        if sign > 0:
            counts[e] += 1
            change = counts[e] == 1
        else:
            counts[e] -= 1
            change = counts[e] == 0
        if change:
            we = w[e]
            gain += we
            u[e] = 0.0 if sign > 0 else we
            if not keep:
                continue
            d = -sign * we
            if keep_prices and lamw.shape[0] == 1:
                # one band (the root prices): one pass updates the plain and the priced rewards
                dl = -sign * lamw[0, e]
                pconst[0] -= sign * (we - lamw[0, e])
                rl0, ovl0 = rl[0], ovl[0]
                for t in range(rew_t_ptr[e], rew_t_ptr[e + 1]):
                    row, x = rew_t_idx[t], rew_t_val[t]
                    r[row] += d * x
                    rl0[row] += dl * x
                if use_ov:
                    for t in range(ov_t_ptr[e], ov_t_ptr[e + 1]):
                        row, x = ov_t_idx[t], ov_t_val[t]
                        ov[row] += d * x
                        ovl0[row] += dl * x
                continue
            if keep_prices:
                # each band's priced rewards in a pass of their own, from the rows its nodes read
                for b in range(lamw.shape[0]):
                    lb = lamw[b, e]
                    pconst[b] -= sign * (we - lb)
                    dl = -sign * lb
                    rlb, r0 = rl[b], row0[0, b]
                    for t in range(rew_t_ptr[e], rew_t_ptr[e + 1]):
                        row = rew_t_idx[t]
                        if row >= r0:
                            rlb[row] += dl * rew_t_val[t]
                    if use_ov:
                        ovlb, o0 = ovl[b], row0[1, b]
                        for t in range(ov_t_ptr[e], ov_t_ptr[e + 1]):
                            row = ov_t_idx[t]
                            if row >= o0:
                                ovlb[row] += dl * ov_t_val[t]
            for t in range(rew_t_ptr[e], rew_t_ptr[e + 1]):
                r[rew_t_idx[t]] += d * rew_t_val[t]
            if use_ov:
                for t in range(ov_t_ptr[e], ov_t_ptr[e + 1]):
                    ov[ov_t_idx[t]] += d * ov_t_val[t]
    return gain


def _cone(nbr, v, depth, cone, dist, layer_end):
    """Breadth-first from ``v`` to ``depth`` moves: ``cone[:layer_end[j]]`` are the nodes within ``j`` moves."""
    cone[0] = v
    dist[v] = 0
    size = 1
    head = 0
    layer_end[0] = 1
    for j in range(1, depth + 1):
        end = size
        while head < end:
            x = cone[head]
            head += 1
            for slot in range(nbr.shape[1]):
                y = nbr[x, slot]
                if y >= 0 and dist[y] < 0:
                    dist[y] = j
                    cone[size] = y
                    size += 1
        layer_end[j] = size
    for t in range(size):
        dist[cone[t]] = -1


def _cone_rows(rew_ptr, rew_idx, rew_val, x, r, cone, layer_end, k, K, n, H, use_ov, ov_ptr, ov_idx, ov_val, ov):
    """Rewards ``r[kk, y]`` (step ``kk + 1``) and overlaps ``ov[kk - 1, y, slot]`` (steps ``kk`` to ``kk + 1``) of the
    weights ``x`` for the steps after ``k``, only at the nodes ``y`` of the cone a walk from step ``k`` can reach."""
    for kk in range(k, K):
        for t in range(layer_end[kk + 1 - k]):
            row = kk * n + cone[t]
            s = 0.0
            for q in range(rew_ptr[row], rew_ptr[row + 1]):
                s += rew_val[q] * x[rew_idx[q]]
            r[row] = s
    if use_ov:
        for kk in range(k + 1, K):
            for t in range(layer_end[kk - k]):
                base = ((kk - 1) * n + cone[t]) * H
                for slot in range(H):
                    row = base + slot
                    s = 0.0
                    for q in range(ov_ptr[row], ov_ptr[row + 1]):
                        s += ov_val[q] * x[ov_idx[q]]
                    ov[row] = s


def _dp(V, r, ov, alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, cone, layer_end):
    """The backward pass of the longest-path bound (the numba version of ``StateBound``'s numpy one; one per
    platform) on flat ``r`` and ``ov`` (zeros without the pairwise overlap), steps ``K .. k + 1``, only on the cone
    (``V`` elsewhere is left as it was and never read).  ``V[k', v, h]`` is the best gain of steps ``k'+1..K`` from
    state ``(v, h)`` at step ``k'`` (``h`` = 0..5 heading in, 6 = none yet; a rotary wing has one slot).  With every
    node as the cone and ``k = -1`` it is the whole DP, step 0 included (a start state: no reward, overlap or
    aliveness at step 0).  A node none of whose states lives at a step (``node_live[k' - 1, v]`` false: unreachable,
    or fixed out) is skipped there: ``V`` must hold ``-inf`` at its states, as a buffer filled with ``-inf`` keeps
    (its owner resets a node-step that dies later)."""
    if fixed:
        _dp_fixed(V, r, ov, alive_pen, node_live, nbr, turn_next, n, K, k, cone, layer_end)
    else:
        _dp_rotary(V, r, ov, alive_pen, node_live, nbr, n, H, K, k, cone, layer_end)


def _dp_fixed(V, r, ov, alive_pen, node_live, nbr, turn_next, n, K, k, cone, layer_end):
    nt = turn_next.shape[1]
    for t in range(layer_end[K - k]):
        v = cone[t]
        for hh in range(HEADING_SLOTS):
            V[K, v, hh] = alive_pen[K - 1, v, hh]
    G = np.empty(6)
    for kk in range(K - 1, max(k, 0), -1):            # steps >= 1: the search's hot loop
        rk = kk * n
        for t in range(layer_end[kk - k]):
            v = cone[t]
            if not node_live[kk - 1, v]:                 # no state of v lives at kk: V there stays -inf
                continue
            base = ((kk - 1) * n + v) * 6
            best_any = -np.inf
            for h in range(6):
                j = nbr[v, h]
                g = -np.inf
                if j >= 0:
                    g = r[rk + j] + V[kk + 1, j, h] - ov[base + h]
                G[h] = g
                best_any = max(best_any, g)
            for hin in range(6):
                if alive_pen[kk - 1, v, hin] < 0.0:
                    V[kk, v, hin] = -np.inf
                    continue
                b = G[turn_next[hin, 0]]
                for ti in range(1, nt):
                    b = max(b, G[turn_next[hin, ti]])
                V[kk, v, hin] = b
            V[kk, v, 6] = best_any + alive_pen[kk - 1, v, 6]
    if k < 0:                                            # step 0 of a start state: no overlap, no aliveness
        for t in range(layer_end[-k]):
            v = cone[t]
            best_any = -np.inf
            for h in range(6):
                j = nbr[v, h]
                G[h] = r[j] + V[1, j, h] if j >= 0 else -np.inf
                best_any = max(best_any, G[h])
            for hin in range(6):
                b = G[turn_next[hin, 0]]
                for ti in range(1, nt):
                    b = max(b, G[turn_next[hin, ti]])
                V[0, v, hin] = b
            V[0, v, 6] = best_any


def _dp_rotary(V, r, ov, alive_pen, node_live, nbr, n, H, K, k, cone, layer_end):
    for t in range(layer_end[K - k]):
        v = cone[t]
        V[K, v, 0] = alive_pen[K - 1, v, 0]
    for kk in range(K - 1, max(k, 0), -1):            # steps >= 1: the search's hot loop
        rk = kk * n
        for t in range(layer_end[kk - k]):
            v = cone[t]
            if not node_live[kk - 1, v]:                 # dead at kk: V there stays -inf
                continue
            base = ((kk - 1) * n + v) * H
            best = -np.inf
            for h in range(H):
                j = nbr[v, h]
                if j >= 0:
                    best = max(best, r[rk + j] + V[kk + 1, j, 0] - ov[base + h])
            V[kk, v, 0] = best + alive_pen[kk - 1, v, 0]
    if k < 0:                                            # step 0 of a start state: no overlap, no aliveness
        for t in range(layer_end[-k]):
            v = cone[t]
            best = -np.inf
            for h in range(H):
                j = nbr[v, h]
                if j >= 0:
                    best = max(best, r[j] + V[1, j, 0])
            V[0, v, 0] = best


def _dp_incumbent(V, r, nbr, allowed, fixed, n, H, K, k, v, h, d, node_k, node_v, alive_pen,
                  seen_ptr, seen_idx, w, mark, best, best_k, best_v, stats, eps):
    """The incumbent heuristic (``StateBound.argmax_walk`` with ``ov=None``) from the node to ``K``, and the walk
    offered."""
    tk = np.empty(K + 1, dtype=np.int64)
    tv = np.empty(K + 1, dtype=np.int64)
    m = _walk_of(node_k, node_v, d, tk, tv)
    kk, vv, hh = k, v, h
    while kk < K:
        _, av, ah = _best_move(V, r, r, -1, nbr, allowed, fixed, n, H, kk, vv, hh)
        if av < 0:
            return
        kk += 1
        vv, hh = av, ah
        tk[m] = kk
        tv[m] = vv
        m += 1
    total = 0.0
    for t in range(m):
        p = (tk[t] - 1) * n + tv[t]
        for q in range(seen_ptr[p], seen_ptr[p + 1]):
            e = seen_idx[q]
            if not mark[e]:
                mark[e] = True
                total += w[e]
    for t in range(m):
        p = (tk[t] - 1) * n + tv[t]
        for q in range(seen_ptr[p], seen_ptr[p + 1]):
            mark[seen_idx[q]] = False
    if total > best[0] + 1e-2 * eps:
        best[0] = total
        for t in range(m):
            best_k[t] = tk[t]
            best_v[t] = tv[t]
        stats[3] = m
        stats[4] = 1


def update_rewards(ids, w, sign, r, ov, use_ov, rew_t_ptr, rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val):
    """Elements ``ids`` covered (``sign = 1``) or uncovered (``-1``): their weights leave (re-enter) ``r`` and ``ov``."""
    for e in ids:
        d = -sign * w[e]
        for t in range(rew_t_ptr[e], rew_t_ptr[e + 1]):
            r[rew_t_idx[t]] += d * rew_t_val[t]
        if use_ov:
            for t in range(ov_t_ptr[e], ov_t_ptr[e + 1]):
                ov[ov_t_idx[t]] += d * ov_t_val[t]


def cone_dp(V, r, ov, alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, v, cone, dist, layer_end):
    """The backward DP from ``K`` to ``k + 1`` on the cone a walk in ``v`` at step ``k`` can reach."""
    _cone(nbr, v, K - k, cone, dist, layer_end)
    _dp(V, r, ov, alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, cone, layer_end)


def beam(K, n, H, fixed, nbr, allowed, alive_pen, seen_ptr, seen_idx, w, V, k0, roots_v, roots_h, width, out):
    """The beam search of :mod:`uavsearch.native.beam`: the best walk's value; its nodes at steps ``k0..K`` are
    written to ``out[k0..K]``."""
    E = w.shape[0]
    ncand = width * H
    cov = np.zeros((width, E), dtype=np.bool_)
    ncov = np.zeros((width, E), dtype=np.bool_)
    val, nval = np.zeros(width), np.zeros(width)
    node, nnode = np.zeros(width, dtype=np.int64), np.zeros(width, dtype=np.int64)
    head, nhead = np.zeros(width, dtype=np.int64), np.zeros(width, dtype=np.int64)
    path, npath = np.zeros((width, K + 1), dtype=np.int64), np.zeros((width, K + 1), dtype=np.int64)
    size = min(width, roots_v.shape[0])
    for i in range(size):
        v = roots_v[i]
        node[i], head[i], path[i, k0] = v, roots_h[i], v
        if k0 > 0:                                   # a free start's first waypoint sees; step 0 does not
            p = (k0 - 1) * n + v
            for j in range(seen_ptr[p], seen_ptr[p + 1]):
                e = seen_idx[j]
                if not cov[i, e]:
                    cov[i, e] = True
                    val[i] += w[e]
    score = np.empty(ncand)
    parent = np.empty(ncand, dtype=np.int64)
    move = np.empty(ncand, dtype=np.int64)
    gain = np.empty(ncand)
    for k in range(k0, K):
        nc = 0
        for i in range(size):
            v, h = node[i], head[i]
            for slot in range(H):
                v2 = nbr[v, slot]
                if v2 < 0 or (fixed and not allowed[h, slot]):
                    continue
                h2 = slot if fixed else 0
                if alive_pen[k, v2, h2] < 0.0 or V[k + 1, v2, h2] == -np.inf:
                    continue
                g = 0.0
                p = k * n + v2
                for j in range(seen_ptr[p], seen_ptr[p + 1]):
                    if not cov[i, seen_idx[j]]:
                        g += w[seen_idx[j]]
                score[nc] = val[i] + g + V[k + 1, v2, h2]
                parent[nc], move[nc], gain[nc] = i, slot, g
                nc += 1
        if nc == 0:
            return -np.inf
        order = np.argsort(-score[:nc], kind="mergesort")          # stable: ties keep the roots' order
        m = min(width, nc)
        for t in range(m):
            c = order[t]
            i, slot = parent[c], move[c]
            v2 = nbr[node[i], slot]
            ncov[t, :] = cov[i, :]
            p = k * n + v2
            for j in range(seen_ptr[p], seen_ptr[p + 1]):
                ncov[t, seen_idx[j]] = True
            nval[t] = val[i] + gain[c]
            nnode[t], nhead[t] = v2, (slot if fixed else 0)
            npath[t, :] = path[i, :]
            npath[t, k + 1] = v2
        cov, ncov = ncov, cov
        val, nval = nval, val
        node, nnode = nnode, node
        head, nhead = nhead, head
        path, npath = npath, path
        size = m
    best = 0
    for i in range(1, size):
        if val[i] > val[best]:
            best = i
    out[:] = path[best, :]
    return val[best]


def dives(moves, ops, w, lamw, rl, ovl, pconst, row0, band, use_prices, roots_k, roots_v, roots_h, thr, ndives, seed,
          counts, u, r, ov, V, Vl, cone, dist, layer_end, out_k0, out_k, out_v, out_h, out_val, out_path):
    """Random dives down the search tree, for the samples of :mod:`uavsearch.native.bands`: from a random root, a
    random child among those whose bound (the search's: the plain one, and the priced one at steps with a band)
    beats ``thr``, until none does.  Every node a dive passes at steps ``k <= K - 2`` is a sample: its walk's
    first step ``out_k0``, its step, node, heading, value and waypoints (``out_path[s, k']``, -1 off the walk).
    The kept rewards ``r``, ``ov`` (and the bands' ``rl``, ``ovl``, ``pconst``, from the rows ``row0`` on, see
    :func:`_count`) must be those of ``counts`` (nothing covered) on entry, and are again on return.  Returns the
    number of samples."""
    K, n, H, fixed, nbr, allowed, turn_next, alive_pen, node_live = moves
    (seen_ptr, seen_idx, rew_ptr, rew_idx, rew_val, ov_ptr, ov_idx, ov_val, use_ov,
     rew_t_ptr, rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val) = ops
    np.random.seed(seed)
    pk = np.empty(K + 2, dtype=np.int64)
    pv = np.empty(K + 2, dtype=np.int64)
    kid_b = np.empty(H)
    kid_v = np.empty(H, dtype=np.int64)
    kid_h = np.empty(H, dtype=np.int64)
    no_forbid = np.zeros((1, 1), dtype=np.bool_)
    nroots = roots_k.shape[0]
    ns = 0
    for _ in range(ndives):
        i = np.random.randint(nroots)
        k, v, h = roots_k[i], roots_v[i], roots_h[i]
        k0 = k
        value = 0.0
        m = 0
        while True:
            # the dive enters (k, v, h): its waypoint covers, and below step K - 1 the node is a sample
            if k > 0:
                value += _count(seen_ptr, seen_idx, (k - 1) * n + v, counts, u, w, r, ov, use_ov, True, rew_t_ptr,
                                rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val, 1.0, use_prices, lamw, rl, ovl,
                                pconst, row0)
            pk[m] = k
            pv[m] = v
            m += 1
            if k > K - 2 or ns >= out_k.shape[0]:
                break
            out_k0[ns], out_k[ns], out_v[ns], out_h[ns], out_val[ns] = k0, k, v, h, value
            out_path[ns, :] = -1
            for j in range(m):
                out_path[ns, pk[j]] = pv[j]
            ns += 1
            _cone(nbr, v, K - k, cone, dist, layer_end)
            nc = _children_of(nbr, allowed, fixed, k, v, h, np.inf, no_forbid, False, kid_b, kid_v, kid_h)
            _dp(V, r, ov, alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, cone, layer_end)
            _lower(kid_b, kid_v, kid_h, nc, value, r, V, k, n, -np.inf)
            bi = band[k] if use_prices else -1
            if bi >= 0:
                _dp(Vl, rl[bi], ovl[bi], alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, cone, layer_end)
                _lower(kid_b, kid_v, kid_h, nc, value + pconst[bi], rl[bi], Vl, k, n, -np.inf)
            alive = 0
            for c in range(nc):
                if kid_b[c] > thr:
                    alive += 1
            if alive == 0:
                break
            pick = np.random.randint(alive)
            for c in range(nc):
                if kid_b[c] > thr:
                    if pick == 0:
                        break
                    pick -= 1
            k, v, h = k + 1, kid_v[c], kid_h[c]
        for j in range(m - 1, -1, -1):
            if pk[j] > 0:
                _count(seen_ptr, seen_idx, (pk[j] - 1) * n + pv[j], counts, u, w, r, ov, use_ov, True, rew_t_ptr,
                       rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val, -1.0, use_prices, lamw, rl, ovl, pconst, row0)
        if ns >= out_k.shape[0]:
            break
    return ns


def band_eval(moves, ops, w, lamw, s_k0, s_k, s_v, s_h, s_val, s_path, target, counts, mark, lu, const0, rl, ovl,
              Vl, cone, dist, layer_end, g, bounds):
    """The priced bound of each sample node (:func:`dives`) at the prices ``lamw = min(lam, w)``: ``value +
    sum_{e uncovered} (w_e - lamw_e)`` plus its priced longest path, into ``bounds``; returns the sum of
    ``bound - target`` over the samples above ``target``, and into ``g`` the sum of their subgradients (the
    pairwise count of the priced DP's maximiser from the node, less one, at each uncovered element priced below
    its weight; zero elsewhere).  ``rl``, ``ovl`` and ``const0`` are the priced rewards, overlaps and constant with
    nothing covered (``counts`` zeros); each sample's prefix is taken off them and given back (:func:`_count` with
    the prices as the weights; ``lu`` is its scratch)."""
    K, n, H, fixed, nbr, allowed, turn_next, alive_pen, node_live = moves
    (seen_ptr, seen_idx, rew_ptr, rew_idx, rew_val, ov_ptr, ov_idx, ov_val, use_ov,
     rew_t_ptr, rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val) = ops
    E = w.shape[0]
    no_bands, no_const, no_rows = np.zeros((1, 1)), np.zeros(1), np.zeros((2, 1), dtype=np.int64)
    g[:] = 0.0
    total = 0.0
    for s in range(s_k.shape[0]):
        k, v, h, value = s_k[s], s_v[s], s_h[s], s_val[s]
        # the prefix covers the mass value, of which it takes lam_covered off the priced rewards
        lam_covered = 0.0
        for t in range(max(s_k0[s], 1), k + 1):
            lam_covered += _count(seen_ptr, seen_idx, (t - 1) * n + s_path[s, t], counts, lu, lamw, rl, ovl, use_ov,
                                  True, rew_t_ptr, rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val, 1.0, False,
                                  no_bands, no_bands, no_bands, no_const, no_rows)
        const = const0 - (value - lam_covered)
        _cone(nbr, v, K - k, cone, dist, layer_end)
        _dp(Vl, rl, ovl, alive_pen, node_live, nbr, turn_next, fixed, n, H, K, k, cone, layer_end)
        best, bv, bh = _best_move(Vl, rl, ovl, -1, nbr, allowed, fixed, n, H, k, v, h)
        bounds[s] = value + const + best if bv >= 0 else -np.inf
        if bv >= 0 and bounds[s] > target:
            total += bounds[s] - target
            for e in range(E):
                if counts[e] == 0 and lamw[e] < w[e] * (1 - 1e-12):
                    g[e] -= 1.0
            # the maximiser from the node: its first waypoint, then the moves the DP takes (overlaps subtracted)
            kk, vv, hh = k + 1, bv, bh
            prev = -1
            while True:
                p = (kk - 1) * n + vv
                if prev >= 0:
                    for q in range(seen_ptr[prev], seen_ptr[prev + 1]):
                        mark[seen_idx[q]] = True
                for q in range(seen_ptr[p], seen_ptr[p + 1]):
                    e = seen_idx[q]
                    if counts[e] == 0 and not mark[e]:
                        g[e] += 1.0
                if prev >= 0:
                    for q in range(seen_ptr[prev], seen_ptr[prev + 1]):
                        mark[seen_idx[q]] = False
                if kk == K:
                    break
                _, nv2, nh2 = _best_move(Vl, rl, ovl, ((kk - 1) * n + vv) * H, nbr, allowed, fixed, n, H, kk, vv, hh)
                if nv2 < 0:
                    break
                prev = p
                kk, vv, hh = kk + 1, nv2, nh2
        for t in range(k, max(s_k0[s], 1) - 1, -1):
            _count(seen_ptr, seen_idx, (t - 1) * n + s_path[s, t], counts, lu, lamw, rl, ovl, use_ov, True,
                   rew_t_ptr, rew_t_idx, rew_t_val, ov_t_ptr, ov_t_idx, ov_t_val, -1.0, False, no_bands, no_bands,
                   no_bands, no_const, no_rows)
    return total


_HELPERS = ("_threshold", "_lower", "_next_node", "_children_of", "_best_move", "_walk_of", "_count", "_cone", "_cone_rows",
            "_dp_fixed", "_dp_rotary", "_dp", "_dp_incumbent")


def compiled(name: str = "dfs"):
    """The compiled kernel ``name`` (:func:`dfs`, :func:`update_rewards`, :func:`cone_dp`, :func:`beam`,
    :func:`dives`, :func:`band_eval` or ``dp``, the full DP), by the one loader (:mod:`.jit`)."""
    table = load(__name__, globals(), ("dfs", "update_rewards", "cone_dp", "beam", "dives", "band_eval"), _HELPERS)
    return table["_dp" if name == "dp" else name]
