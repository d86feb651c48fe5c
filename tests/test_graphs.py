import math

import numpy as np
import pytest

from uavsearch.problem import fixed_wing_line_graph
from uavsearch.graphs import (fov_matrix, hex_lattice, node_rewards,
                              platform_graph, reachability_matrix, reduced_node_set, relocation_steps)
from uavsearch.scenario import Sensor


def test_lattice_neighbours_are_at_distance_l_and_headings_60_degrees():
    lat = hex_lattice(40, 40, 4.0)
    nbr = lat.neighbours()
    for h in range(6):
        ok = nbr[:, h] >= 0
        dx = lat.x[nbr[ok, h]] - lat.x[ok]
        dy = lat.y[nbr[ok, h]] - lat.y[ok]
        assert np.allclose(np.hypot(dx, dy), 4.0)
        assert np.allclose(np.degrees(np.arctan2(dy, dx)) % 360, 60 * h)
    assert lat.x.min() >= 0 and lat.x.max() <= 40 and lat.y.max() <= 40


def test_fixed_wing_line_graph_turns_at_most_60_degrees():
    lat = hex_lattice(30, 30, 4.0)
    G = platform_graph(lat, np.arange(lat.num_nodes), rotary=False)
    LG = fixed_wing_line_graph(G)
    assert LG.number_of_nodes() == G.number_of_edges()
    for (u, v), (v2, w) in LG.edges:
        assert v == v2 and w != u
        turn = (G.edges[v, w]["heading"] - G.edges[u, v]["heading"]) % 6
        assert turn in (0, 1, 5)
    assert max(d for _, d in LG.out_degree) == 3
    back = fixed_wing_line_graph(G, turns=(-1, 0, 1, 3))
    assert any(u == w for (u, _), (_, w) in back.edges)


def test_rotary_graph_hovers():
    lat = hex_lattice(20, 20, 4.0)
    G = platform_graph(lat, np.arange(lat.num_nodes), rotary=True)
    assert all(G.has_edge(v, v) for v in G.nodes)
    assert not any(platform_graph(lat, np.arange(lat.num_nodes), rotary=False).has_edge(v, v) for v in G.nodes)


def test_fov_matrix_matches_a_loop_over_cells():
    lat = hex_lattice(15, 12, 4.0)
    F = fov_matrix(lat.xy, (12, 15), 1.0, Sensor.paper()).toarray()
    for v in range(lat.num_nodes):
        for iy in range(12):
            for ix in range(15):
                d = math.hypot(ix + 0.5 - lat.x[v], iy + 0.5 - lat.y[v])
                assert F[iy * 15 + ix, v] == (d <= 2.5 + 1e-9)


def test_reduced_graph_is_weighted_by_the_map():
    """Sect. 3.2 as printed (unweighted) keeps every interior node; the weighted test keeps the mass."""
    lat = hex_lattice(40, 40, 4.0)
    F = fov_matrix(lat.xy, (40, 40), 1.0, Sensor.paper())
    prior = np.zeros((40, 40))
    prior[5, 5] = 1.0
    kept = reduced_node_set(node_rewards(F, prior[None]), 1e-3)
    assert 1 <= kept.size <= 3
    assert np.all(np.hypot(lat.x[kept] - 5.5, lat.y[kept] - 5.5) <= 2.5)
    unweighted = np.asarray(F.sum(axis=0)).ravel()  # sum_c pg(v, c): the same for all interior nodes
    interior = (lat.x > 3) & (lat.x < 37) & (lat.y > 3) & (lat.y < 37)
    assert np.unique(unweighted[interior]).size <= 3


def test_reachability_matrix_eq_8():
    xy = np.array([[0.0, 0.0], [10.0, 0.0], [30.0, 0.0]])
    steps = relocation_steps(xy, (0.0, 0.0), 10.0)
    assert steps.tolist() == [1, 1, 3]
    R, k_prime = reachability_matrix(steps, 3)
    assert k_prime == 1
    assert R.tolist() == [[True, True, False], [True, True, False], [True, True, True]]
    assert relocation_steps(xy, (0.0, 0.0), math.inf).tolist() == [1, 1, 1]


@pytest.mark.parametrize("rotary", [False, True])
def test_walk_structure_moves_equal_the_networkx_graphs(rotary):
    """The vectorised state transitions used by the models and solvers are the NetworkX (line) graph's arcs."""
    from uavsearch.problem import build_problem
    from uavsearch.problem.kinematics import NO_HEADING
    from uavsearch.scenario import Drift, Platform, Scenario

    rng = np.random.default_rng(1)
    prior = rng.random((14, 18))
    sc = Scenario(prior=prior / prior.sum(), drift=Drift(1, 0),
                  platform=Platform("rotary-wing" if rotary else "fixed-wing"))
    p = build_problem(sc, K=3, tau=0.0)
    S = p.structure
    T = S.transitions.tocoo()
    ids = p.nodes
    if rotary:
        assert {(int(ids[a]), int(ids[b])) for a, b in zip(T.row, T.col)} == set(p.graph.edges)
        return
    LG = fixed_wing_line_graph(p.graph)
    heading = {e: d["heading"] for e, d in p.graph.edges.items()}
    moves = set()
    for a, b in zip(T.row, T.col):
        v, h = divmod(int(a), 7)
        w, h2 = divmod(int(b), 7)
        if h == NO_HEADING:
            continue
        u = next((x for x in p.graph.predecessors(int(ids[v])) if heading[(x, int(ids[v]))] == h), None)
        if u is not None:  # a state whose previous node lies outside G has no line-graph node
            moves.add(((u, int(ids[v])), (int(ids[v]), int(ids[w]))))
    assert moves == set(LG.edges)


def test_a_footprint_wider_than_the_grid_sees_the_grid_and_no_more():
    """The box of cell offsets is clipped to the grid: a FOV radius far beyond it gives the matrix a brute-force
    distance test gives (every cell from every node), without building a box of the radius's size."""
    import numpy as np

    from uavsearch.graphs import hex_lattice
    from uavsearch.graphs.footprint import fov_matrix
    from uavsearch.scenario import Sensor

    ny, nx = 7, 9
    lat = hex_lattice(nx * 1.0, ny * 1.0, 2.0)
    for r in (3.0, 11.0, 200.0):
        F = fov_matrix(lat.xy, (ny, nx), 1.0, Sensor.from_fov_radius(r)).toarray()
        cy, cx = np.divmod(np.arange(ny * nx), nx)
        d = np.hypot(cx[:, None] + 0.5 - lat.xy[None, :, 0], cy[:, None] + 0.5 - lat.xy[None, :, 1])
        assert np.array_equal(F, Sensor.from_fov_radius(r).in_fov(d).astype(float))
