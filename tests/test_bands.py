"""Price bands (uavsearch.native.bands): one Lagrangian price vector per band of steps, fitted to sampled nodes.

Every price vector gives a valid bound, so the search with bands (fitted, or drawn at random) must prove
enumeration's optimum on every conformance case, maps of mass 1e-3 and 1e-6 included; the fit's evaluation kernel
must give the bound the numpy DP gives; the dives' samples must be walks of the problem with their exact values.
"""

import numpy as np
import pytest

from cases import CASES
from uavsearch.native.bands import PriceBands, _Kernels, fit_price_bands
from uavsearch.native.search import BranchAndBound

NEG = -np.inf
FREE = [c for c in CASES if "free" in c.id or "reloc" in c.id]


def _mass(p):
    return max(float(p.elements.weights.sum()), 1e-300)


@pytest.mark.parametrize("case", FREE, ids=lambda c: c.id)
def test_fitted_and_random_bands_prove_the_optimum(case, problems, oracle):
    """The search with fitted bands, and with bands of random prices on random bands of steps, proves
    enumeration's optimum; its bound at the end is at least the optimum (the compiled and the Python search,
    node for node, in test_native.py)."""
    p = problems(case)
    best, _, _ = oracle(case.id, p)
    tol = 1e-9 * _mass(p)
    s = BranchAndBound(p, price_bands=True)
    finished, bound = s.solve()
    assert finished and s.best_value == pytest.approx(best, rel=1e-9, abs=1e-15)
    assert bound >= best - tol
    rng = np.random.default_rng(abs(hash(case.id)) % 2**32)
    for trial in range(3):
        s = BranchAndBound(p, price_bands=False)
        B = int(rng.integers(1, 4))
        lams = rng.uniform(0.0, 1.0, size=(B, s.bm.E)) * s.bm.w[None, :]
        band_of = rng.integers(-1, B, size=p.K + 1).astype(np.int64)
        s.bands = PriceBands(lams, band_of)
        finished, bound = s.solve()
        assert finished and s.best_value == pytest.approx(best, rel=1e-9, abs=1e-15), trial
        assert bound >= best - tol


@pytest.mark.parametrize("case", FREE[:6], ids=lambda c: c.id)
def test_band_eval_is_the_numpy_bound_and_dives_are_walks(case, problems):
    """Each dive sample is a walk of the problem (its moves allowed, its states alive) worth its recorded value; the
    fit's compiled evaluation of a sample's priced bound is the numpy DP's ``value + sum(u - min(lam, u)) + best
    child``, at the plain prices (``lam = w``) and at random ones."""
    p = problems(case)
    s = BranchAndBound(p, price_bands=False)
    roots = s.prepare()
    if s.best_value == NEG or not roots:
        pytest.skip("no incumbent")
    bm = s.bm
    kern = _Kernels(bm)
    thr = -1.0                                             # every child survives: the dives reach step K - 2
    samples = kern.dives(roots, PriceBands.single(s.lam, s.price_depth, p.K), thr, 20, 3)
    s_k0, s_k, s_v, s_h, s_val, s_path = samples
    assert s_k.size > 0
    rng = np.random.default_rng(5)
    for lam in (bm.w, rng.uniform(0, 1, bm.E) * bm.w):
        _, _, bounds = kern.evaluate(lam, samples, thr)
        for i in range(min(s_k.size, 40)):
            k, v, h = int(s_k[i]), int(s_v[i]), int(s_h[i])
            path = [(t, int(s_path[i, t])) for t in range(max(int(s_k0[i]), 1), k + 1)]
            assert path[-1] == (k, v) and all(s_path[i, t] < 0 for t in range(k + 1, p.K + 1))
            assert bm.path_value(path) == pytest.approx(s_val[i], rel=1e-12, abs=1e-15)
            for (ka, va), (kb, vb) in zip(path, path[1:]):
                assert kb == ka + 1 and vb in bm.nbr[va]
            u = bm.w.copy()
            for t, x in path:
                u[bm.seen(t, x)] = 0.0
            lu = np.minimum(lam, u)
            V, r = bm.value_to_go(lu, k + 1)
            kids = [r[k, v2] + V[k + 1][v2, h2 if bm.fixed else 0] for v2, h2 in bm.moves(v, h)]
            kids = [x for x in kids if x > NEG]
            want = s_val[i] + float((u - lu).sum()) + max(kids) if kids else NEG
            assert bounds[i] == pytest.approx(want, rel=1e-9, abs=1e-12 * _mass(p))


def test_the_fit_records_what_it_did_and_is_an_option():
    """On a dense map the fit uses bands that cut the plain bound's excess on their samples; the record says what it
    did (result ``extra.price_bands``), ``--solver-option price_bands=false`` switches it off (the same optimum), and a
    value that is not a boolean is refused at the boundary."""
    from uavsearch.errors import InputError
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance
    from uavsearch.solvers import SolveOptions, solve

    p = build_problem(dense_instance(0), 12, dilated=False)
    s = BranchAndBound(p)
    roots = s.prepare()
    bands = fit_price_bands(s, roots)
    assert bands is not None and bands.band_of.shape == (p.K + 1,)
    rec = bands.record
    assert rec["samples"] > 0 and rec["bands"]
    for b in rec["bands"]:
        if b["used"]:
            assert b["band_excess"] <= 0.95 * b["plain_excess"]
            assert (bands.band_of[b["steps"][0]:b["steps"][1] + 1] >= 0).all()
    assert bands.lams.shape[1] == s.bm.E and (bands.lams >= 0).all() and (bands.lams <= s.bm.w + 1e-15).all()
    on = solve(p, "bnb", options=SolveOptions(solver_options={"price_bands": "true"}))
    off = solve(p, "bnb", options=SolveOptions(solver_options={"price_bands": "false"}))
    assert on.objective == pytest.approx(off.objective, rel=1e-12)
    assert "price_bands" in on.extra and "price_bands" not in off.extra
    assert on.extra["price_bands"]["price_vectors"] >= 1
    with pytest.raises(InputError, match="price_bands"):
        solve(p, "bnb", options=SolveOptions(solver_options={"price_bands": "maybe"}))


def test_the_fit_is_the_same_on_one_process_or_two():
    """The bands of a round are fitted independently, on two processes when the search has them: the same price
    vectors and the same bands either way."""
    from uavsearch.native.parallel import can_fork
    from uavsearch.problem import build_problem
    from uavsearch.scenario import dense_instance

    if not can_fork():
        pytest.skip("no fork")
    p = build_problem(dense_instance(1), 12, dilated=False)
    fits = []
    for workers in (1, 2):
        s = BranchAndBound(p)
        roots = s.prepare()
        s.workers = workers
        fits.append(fit_price_bands(s, roots))
    one, two = fits
    assert one.record["rounds"] == two.record["rounds"] >= 1
    assert np.array_equal(one.band_of, two.band_of) and np.array_equal(one.lams, two.lams)
