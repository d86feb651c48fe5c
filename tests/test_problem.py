import math

import numpy as np
import pytest

from uavsearch.errors import InputError
from uavsearch.problem import PRINTED_14_TURNS
from uavsearch.problem import Relocation, StartState, build_problem, check_walk, make_walk, parse_start
from uavsearch.scenario import Drift, Platform, Scenario, dense_instance


def _tiny(kind="fixed-wing", drift=(1, 0), reloc=math.inf, shape=(12, 16), seed=0):
    rng = np.random.default_rng(seed)
    prior = rng.random(shape)
    prior /= prior.sum() * 1.25
    return Scenario(prior=prior, drift=Drift(*drift), platform=Platform(kind=kind, relocation_speed=reloc))


def test_location_matrix_matches_geometry_cell_by_cell():
    sc = _tiny(drift=(1, 1))
    p = build_problem(sc, K=4, tau=0.0)
    ny, nx = sc.shape
    xy = p.xy
    for e, c in enumerate(p.elements.cells):
        iy0, ix0 = divmod(int(c), nx)
        for k in range(1, 5):
            ix, iy = ix0 + k, iy0 + k
            row = p.elements.location[k - 1][e].toarray().ravel()
            if not (0 <= ix < nx and 0 <= iy < ny):
                assert row.sum() == 0
                continue
            d = np.hypot(ix + 0.5 - xy[:, 0], iy + 0.5 - xy[:, 1])
            assert np.array_equal(row > 0, d <= sc.sensor.fov_radius + 1e-9)
    assert np.allclose(p.elements.weights, sc.prior.ravel()[p.elements.cells])


def test_elements_only_for_cells_some_node_sees():
    sc = _tiny()
    p = build_problem(sc, K=3, tau=0.0)
    assert np.all(np.diff(p.elements.coverage.indptr) > 0)


def test_relocation_offsets_time_and_restricts_reach():
    sc = _tiny(reloc=6.0, shape=(20, 40))
    p = build_problem(sc, K=4, start=Relocation(0.0, 0.0), tau=0.0)
    assert p.reach[0].sum() < p.reach[-1].sum() <= p.n
    far = build_problem(sc, K=4, start=Relocation(-3.0, -3.0), tau=0.0)
    assert far.time_offset == 0  # nearest node is within one relocation step


def test_start_state_puts_v0_and_previous_node_in_the_model():
    sc = _tiny()
    from uavsearch.graphs import hex_lattice

    lat = hex_lattice(*sc.extent, 4.0)
    v, _ = lat.nearest(8, 6)
    p = build_problem(sc, K=3, start=StartState(float(lat.x[v]), float(lat.y[v]), 0), tau=0.0)
    prev, v0 = p.start_nodes
    assert p.nodes[v0] == v
    assert lat.x[p.nodes[prev]] == pytest.approx(lat.x[v] - 4) and lat.y[p.nodes[prev]] == pytest.approx(lat.y[v])


def test_bad_inputs_name_the_field():
    sc = _tiny()
    with pytest.raises(InputError, match="K=0"):
        build_problem(sc, K=0)
    with pytest.raises(InputError, match="tau"):
        build_problem(sc, K=2, tau=float("nan"))
    with pytest.raises(InputError, match="start"):
        build_problem(sc, K=2, start=StartState(500.0, 500.0, 0))
    with pytest.raises(InputError, match="start.heading"):
        StartState(4.0, 3.0, 45)
    with pytest.raises(InputError, match="tau"):
        build_problem(sc, K=2, tau=10.0)
    with pytest.raises(InputError, match="start"):
        parse_start("1,2,3,4")


def test_unreachable_start_state_is_an_error_not_an_infeasible_model():
    prior = np.zeros((40, 40))
    prior[2:6, 2:6] = 1 / 16
    sc = Scenario(prior=prior, drift=Drift(0, 0))
    from uavsearch.graphs import hex_lattice

    lat = hex_lattice(40, 40, 4.0)
    v, _ = lat.nearest(34, 34)
    with pytest.raises(InputError, match="no feasible 3-step walk"):
        build_problem(sc, K=3, start=StartState(float(lat.x[v]), float(lat.y[v]), 0))


def _back_flight():
    """A 3-step problem and the walk a -> b -> a, which flies straight back (a 180-degree turn)."""
    p = build_problem(_tiny(), K=3, tau=0.0)
    nbr = p.structure.neighbours
    a = next(i for i in range(p.n) if nbr[i, 0] >= 0)
    b = int(nbr[a, 0])
    return p, a, b, make_walk(p, [1, 2, 3], [a, b, a])


def test_check_walk_flags_back_flight_and_gaps():
    p, a, b, back = _back_flight()
    # a student reads the step, the coordinates, the rule and the paper's equation
    (msg,) = check_walk(p, back)
    x, y = p.lattice.x[p.nodes[b]], p.lattice.y[p.nodes[b]]
    assert msg.startswith(f"step 2 -> 3: ({x:.4g}, {y:.4g})") and "turns 180 degrees" in msg and "eq. (14)" in msg
    c = next(i for i in range(p.n) if np.hypot(p.lattice.x[p.nodes[i]] - p.lattice.x[p.nodes[a]],
                                               p.lattice.y[p.nodes[i]] - p.lattice.y[p.nodes[a]]) > 2.5 * 4.0)
    jump = make_walk(p, [1, 2, 3], [c, a, b])
    assert any("step 1 -> 2" in e and "breaks adjacency, eq. (13)" in e for e in check_walk(p, jump))
    assert check_walk(p.with_turns(PRINTED_14_TURNS), back) == []
    assert p.with_turns(PRINTED_14_TURNS).with_turns(p.turns).turns == p.turns and p.with_turns(p.turns) is p
    gap = make_walk(p, [1, 3], [a, b])
    assert any("consecutive" in e for e in check_walk(p, gap))
    # the same findings as records a figure marks: the move, its two ends and the equation
    from uavsearch.problem import rule_breaks

    (rb,) = rule_breaks(p, back)
    ax_, ay_ = p.lattice.x[p.nodes[a]], p.lattice.y[p.nodes[a]]
    assert (rb.equation, rb.step, rb.text) == ("14", 2, msg) and np.allclose(rb.points, [(x, y), (ax_, ay_)])
    jumps = [r for r in rule_breaks(p, jump) if r.equation == "13"]
    assert len(jumps) == 1 and jumps[0].step == 1 and len(jumps[0].points) == 2


def test_a_walk_figure_marks_each_broken_rule_where_it_breaks(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from uavsearch.field import plots
    from uavsearch.problem import rule_breaks

    p, _, _, back = _back_flight()
    drawn = {}
    real_save = plots.save_figure_atomic

    def keep(fig, path, **kw):
        drawn["fig"] = fig
        return real_save(fig, path, **kw)

    plots.save_figure_atomic, saved = keep, plots.save_figure_atomic
    try:
        out = plots.walk_figure(p, back, tmp_path / "broken.png", broken=rule_breaks(p, back))
    finally:
        plots.save_figure_atomic = saved
    assert out.stat().st_size > 0
    fig = drawn["fig"]
    big = fig.axes[0]
    texts = [t.get_text() for t in big.texts]
    assert "[1] eq. 14" in texts                        # the mark carries the rule's number and equation
    (rb,) = rule_breaks(p, back)
    segs = [ln for ln in big.lines if ln.get_color() == "crimson" and len(ln.get_xdata()) == 2]
    assert any(np.allclose(np.c_[ln.get_xdata(), ln.get_ydata()], rb.points) for ln in segs)
    titles = [ax.get_title() for ax in fig.axes]
    assert "k = 3 - breaks a rule" in titles and "k = 2" in titles   # the panel of the step the move lands on
    assert "[1] step 2 -> 3" in fig._supxlabel.get_text()


def test_paper_scale_preprocessing_is_vectorised():
    p = build_problem(dense_instance(0), K=14)
    assert p.elements.num_elements > 1000 and p.n > 100
    assert p.elements.coverage.shape == (p.elements.num_elements, 14 * p.n)
