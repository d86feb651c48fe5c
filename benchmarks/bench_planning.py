"""Solve times across K, lattice size, formulation and backend (pytest-benchmark).

Model build and solve are timed separately.  Each run records status,
objective, bound, gap, nodes and model size in ``extra_info``; every solve has
a time limit, and a run that hits it is recorded with status ``feasible`` /
``no_solution``, not dropped.

    pytest benchmarks --benchmark-only --benchmark-json=bench.json
    UAVSEARCH_BENCH_SMOKE=1 pytest benchmarks --benchmark-only      # CI smoke mode
"""

from __future__ import annotations

import os

import pytest

from conftest import SMOKE, grid, scaled_dense_scenario
from uavsearch.models import build_spec
from uavsearch.problem import StartState, build_problem
from uavsearch.scenario import Platform, Sensor, dense_instance, scattered_instance
from uavsearch.solvers import SolveOptions, available_backends, solve

TIME_LIMIT = float(os.environ.get("UAVSEARCH_BENCH_TIME_LIMIT", "60"))



def _problem(cache, kind, seed, K, start="free"):
    key = (kind, seed, K, start)
    if key not in cache:
        sc = dense_instance(seed) if kind == "dense" else scattered_instance(seed)
        st = None
        if start == "state":
            from uavsearch.graphs import hex_lattice

            w, h = sc.extent
            lat = hex_lattice(w, h, sc.platform.spacing)
            v, _ = lat.nearest(w / 2, 0.3 * h)
            st = StartState(float(lat.x[v]), float(lat.y[v]), 0.0)
        cache[key] = build_problem(sc, K, st, dilated=False)   # the paper's reduced graph
    return cache[key]


def _record(benchmark, result, **more):
    benchmark.extra_info.update({
        "status": result.status.value, "objective": result.objective, "bound": result.bound, "gap": result.gap,
        "nodes": result.nodes, "build_seconds": result.build_seconds, "solve_seconds": result.solve_seconds,
        "model_size": None if result.size is None else vars(result.size), "time_limit": TIME_LIMIT,
        "root_bound": result.extra.get("root_bound") if hasattr(result, "extra") else None, **more,
    })


MILP = [b for b in ("highs", "scip", "cpsat", "cvxpy") if b in available_backends()]


@pytest.mark.parametrize("kind", grid(["dense", "scattered"], ["scattered"]))
@pytest.mark.parametrize("K", grid([6, 8, 10, 12, 14], [4]))
@pytest.mark.parametrize("formulation", grid(["paper-corrected", "paper-reduced", "flow", "flow-fixed", "paper-fixed"],
                                             ["flow", "flow-fixed"]))
def test_model_build(benchmark, problem_cache, kind, K, formulation):
    problem = _problem(problem_cache, kind, 0, K)
    spec = benchmark(build_spec, problem, formulation)
    benchmark.extra_info.update({"model_size": vars(spec.size()), "kind": kind, "K": K})


@pytest.mark.parametrize("kind", grid(["dense", "scattered"], ["scattered"]))
@pytest.mark.parametrize("K", grid([6, 8, 10], [4]))
@pytest.mark.parametrize("formulation", grid(["paper-corrected", "flow", "flow-fixed", "paper-fixed"], ["flow", "flow-fixed"]))
@pytest.mark.parametrize("backend", grid(MILP, ["highs"]))
def test_milp_solve(benchmark, problem_cache, kind, K, formulation, backend):
    problem = _problem(problem_cache, kind, 0, K)
    # the spec is built inside the timed call: for the -fixed formulations the fixing is part of the cost
    opts = SolveOptions(time_limit=TIME_LIMIT)
    result = benchmark.pedantic(solve, args=(problem, backend, formulation, opts), rounds=1, iterations=1)
    _record(benchmark, result, kind=kind, K=K, formulation=formulation, backend=backend)


@pytest.mark.parametrize("start", grid(["free", "state"], ["free"]))
@pytest.mark.parametrize("kind", grid(["dense", "scattered"], ["scattered"]))
@pytest.mark.parametrize("K", grid([6, 8, 10, 12, 14, 16, 18, 20], [4]))
def test_native_solve(benchmark, problem_cache, kind, K, start):
    problem = _problem(problem_cache, kind, 0, K, start)
    opts = SolveOptions(time_limit=TIME_LIMIT)
    solve(problem, "bnb", options=SolveOptions(time_limit=1.0))  # compile the numba kernels outside the timing
    result = benchmark.pedantic(solve, args=(problem, "bnb"), kwargs={"options": opts}, rounds=grid(3, 1),
                                iterations=1)
    _record(benchmark, result, kind=kind, K=K, start=start, backend="bnb")


@pytest.mark.parametrize("size", grid([(28, 36), (100, 100), (250, 250), (500, 500)], [(28, 36)]))
@pytest.mark.parametrize("K", grid([6, 14], [4]))
def test_preprocessing_vs_grid_size(benchmark, size, K):
    ny, nx = size
    problem = benchmark(build_problem, scaled_dense_scenario(ny, nx), K)
    benchmark.extra_info.update({"grid": f"{nx}x{ny}", "K": K, "reduced_nodes": problem.n,
                                 "elements": problem.elements.num_elements})


@pytest.mark.parametrize("spacing_over_radius", grid([1.2, 1.6, 2.0], [1.6]))
def test_native_solve_vs_lattice_spacing(benchmark, spacing_over_radius):
    """Platform spacing relative to the FOV radius: denser lattices mean more overlap and more nodes."""
    radius = 2.5
    sc = dense_instance(0, platform=Platform(speed=spacing_over_radius * radius), sensor=Sensor.from_fov_radius(radius))
    problem = build_problem(sc, grid(10, 4))
    result = benchmark.pedantic(solve, args=(problem, "bnb"), kwargs={"options": SolveOptions(time_limit=TIME_LIMIT)},
                                rounds=1, iterations=1)
    _record(benchmark, result, spacing=spacing_over_radius * radius, reduced_nodes=problem.n)


BOUNDS = {"overlap-ignoring": dict(pairwise=False, lagrangian_iterations=0),
          "pairwise": dict(pairwise=True, lagrangian_iterations=0),
          "pairwise+lagrangian": dict(pairwise=True, lagrangian_iterations=40),
          # the same search run by the Python loop instead of the compiled one (the nodes are the same)
          "pairwise+lagrangian+python-search": dict(pairwise=True, lagrangian_iterations=40, compiled=False),
          # prices re-split by subgradient steps at every node of the first 6 waypoints (issue 10 ablation)
          "pairwise+lagrangian+node-prices": dict(pairwise=True, lagrangian_iterations=40, node_price_depth=6,
                                                  node_price_iterations=3),
          # the search's state fixing switched off (it is on in every other variant; issue 24's eighth part)
          "pairwise+lagrangian+no-state-fixing": dict(pairwise=True, lagrangian_iterations=40, state_fixing=False),
          # price bands (native/bands.py) forced on below their default K (the ninth part)
          "pairwise+lagrangian+price-bands": dict(pairwise=True, lagrangian_iterations=40, price_bands=True)}


@pytest.mark.parametrize("bound", grid(list(BOUNDS), ["pairwise+lagrangian"]))
@pytest.mark.parametrize("K", grid([10, 14, 18], [4]))
def test_native_bound_variants(benchmark, problem_cache, bound, K):
    """The native search with the plain overlap-ignoring bound, the pairwise bound, and Lagrangian prices."""
    from uavsearch.native.search import BranchAndBound

    problem = _problem(problem_cache, grid("dense", "scattered"), 0, K)
    BranchAndBound(problem, **BOUNDS[bound]).solve()  # compile once

    def run():
        bb = BranchAndBound(problem, time_limit=TIME_LIMIT, **BOUNDS[bound])
        finished, proved = bb.solve()
        return bb, finished, proved

    bb, finished, proved = benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update({"status": "optimal" if finished else "feasible", "objective": bb.best_value,
                                 "bound": proved, "nodes": bb.nodes, "root_bound": bb.root_bound, "K": K,
                                 "state_fixing": bb.state_fixing_result,
                                 "price_bands": (bb.bands.record if bb.bands is not None and bb.bands.record
                                                 else None)})


@pytest.mark.parametrize("K", grid([14, 20, 24, 30], [4]))
def test_root_bound_lp_over_walks(benchmark, problem_cache, K):
    """The LP over walks by column generation (the best bound prices give), beside bnb's subgradient root bound."""
    from uavsearch.native.search import fix_nodes
    from uavsearch.native.walk_lp import walk_lp_bound

    problem, _ = fix_nodes(_problem(problem_cache, grid("dense", "scattered"), 0, K))
    result = benchmark.pedantic(walk_lp_bound, args=(problem,), rounds=1, iterations=1)
    benchmark.extra_info.update({"K": K, "bound": result.bound, "subgradient_bound": result.subgradient_bound,
                                 "converged": result.converged, "iterations": result.iterations,
                                 "columns": result.columns, "walk_value": result.value})


@pytest.mark.parametrize("K", grid([6, 10, 14], [3]))
@pytest.mark.parametrize("builder", ["matrix", "algebraic"])
def test_build_paper_corrected_matrix_vs_algebraic(benchmark, problem_cache, builder, K):
    """Build time of paper-corrected: the matrix builder (models/paper.py) against its algebraic CVXPY twin
    (models/algebraic.py), each up to the point a solver can take it (CVXPY: canonicalised problem data)."""
    from uavsearch.models.algebraic import build_algebraic

    p = _problem(problem_cache, "dense", 0, K)

    def run():
        if builder == "matrix":
            spec = build_spec(p, "paper-corrected")
            return spec.A.shape
        prob = build_algebraic(p).cvxpy_problem
        data, _, _ = prob.get_problem_data("HIGHS")
        return data["A"].shape

    shape = benchmark.pedantic(run, rounds=1 if K >= 10 else 3, iterations=1)
    benchmark.extra_info.update({"builder": builder, "K": K, "rows": int(shape[0]), "columns": int(shape[1])})


# -- issue 10: the native solver at long horizons and on large areas (time, nodes, root bound, final gap) ---------

LONG_LIMIT = float(os.environ.get("UAVSEARCH_BENCH_LONG_LIMIT", "480"))   # the paper's K x 20 s at K = 24


@pytest.mark.parametrize("seed", grid([0, 1, 2], [0]))
@pytest.mark.parametrize("kind", grid(["dense", "scattered"], ["scattered"]))
@pytest.mark.parametrize("K", grid([16, 18, 20, 24], [5]))
def test_native_long_horizon(benchmark, problem_cache, kind, K, seed):
    problem = _problem(problem_cache, kind, seed, K)
    solve(problem, "bnb", options=SolveOptions(time_limit=1.0))  # compile the kernels outside the timing
    result = benchmark.pedantic(solve, args=(problem, "bnb"), kwargs={"options": SolveOptions(time_limit=LONG_LIMIT)},
                                rounds=1, iterations=1)
    _record(benchmark, result, kind=kind, K=K, seed=seed, backend="bnb", long_limit=LONG_LIMIT)


@pytest.mark.parametrize("size", grid([(500, 500)], [(40, 40)]))
def test_native_large_area(benchmark, size):
    """The dense prior scaled to a 500 x 500 grid (sigma^2 in proportion), K = 14: the issue's larger area."""
    ny, nx = size
    problem = build_problem(scaled_dense_scenario(ny, nx), grid(14, 4), dilated=False)
    solve(problem, "bnb", options=SolveOptions(time_limit=1.0))
    result = benchmark.pedantic(solve, args=(problem, "bnb"), kwargs={"options": SolveOptions(time_limit=LONG_LIMIT)},
                                rounds=1, iterations=1)
    _record(benchmark, result, grid=f"{nx}x{ny}", reduced_nodes=problem.n, backend="bnb")


# -- issue 13: a team of two aircraft (joint model vs the sequential heuristic) -------------------------------------

@pytest.mark.parametrize("K", grid([6, 8, 10, 12], [3]))
@pytest.mark.parametrize("solver", ["bnb", "highs", "sequential"])
def test_team_of_two(benchmark, K, solver):
    from uavsearch.problem.team import build_team
    from uavsearch.solvers.team import solve_team

    sc = scattered_instance(3) if SMOKE else dense_instance(0)
    team = build_team(sc, [Platform(), Platform()], K, dilated=False)
    result = benchmark.pedantic(solve_team, args=(team, solver, "flow"), kwargs={"options": SolveOptions(time_limit=TIME_LIMIT)},
                                rounds=1, iterations=1)
    benchmark.extra_info.update({"status": result.status.value, "objective": result.objective, "bound": result.bound,
                                 "gap": result.gap, "K": K, "solver": solver, "time_limit": TIME_LIMIT, "nodes": result.nodes,
                                 "root_bound": result.extra.get("root_bound"),
                                 "model_size": None if result.size is None else vars(result.size)})


@pytest.mark.parametrize("variant", ["default", "root-order", "no-symmetry", "no-prices", "prices-everywhere",
                                     "node-prices", "python-last-aircraft"])
def test_team_bnb_ablation(benchmark, variant):
    """What each idea of the team branch and bound buys (dense-0, two fixed wings, K = 6; smoke: K = 3)."""
    from uavsearch.problem.team import build_team
    from uavsearch.solvers.team import sequential
    from uavsearch.native.team import TeamBranchAndBound

    kw = {"default": {}, "root-order": {"symmetry": "roots"}, "no-symmetry": {"symmetry": False},
          "no-prices": {"priced": False},
          "prices-everywhere": {"price_search": "all"},
          "node-prices": {"price_search": "all", "node_price_depth": 1},
          "python-last-aircraft": {"compiled": False}}[variant]
    K = 3 if SMOKE else 6
    team = build_team(scattered_instance(3) if SMOKE else dense_instance(0), [Platform(), Platform()], K, dilated=False)
    seed = sequential(team)
    paths = [[(wp.k, m.index_of(wp.node)) for wp in w.waypoints] for m, w in zip(team.members, seed.walks)]

    def run():
        s = TeamBranchAndBound(team, time_limit=TIME_LIMIT, **kw)
        s.offer(paths)
        return s, s.solve()

    s, (finished, bound) = benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update({"variant": variant, "K": K, "finished": finished, "nodes": s.nodes,
                                 "objective": s.best_value, "bound": bound, "root_bound": s.root_bound,
                                 "plain_root_bound": s.plain_root_bound})
