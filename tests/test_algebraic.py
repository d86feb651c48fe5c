"""The algebraic CVXPY twin of paper-corrected: the same feasible set and the same optimum as the matrix builder."""

from __future__ import annotations

import numpy as np
import pytest
from cases import CASES

from uavsearch.models import build_spec
from uavsearch.models.algebraic import build_algebraic
from uavsearch.solvers.enumeration import _enumerate

QUICK = {c.id for c in CASES[14::7]}       # every 7th case, less the two heaviest (0: 10.5 s, 7: 3.9 s): the slow set runs them


def _points(problem, spec, rng, walks, extra=200):
    """0/1 points to test membership on: every walk, each walk with one z_v bit flipped, random points."""
    pts = []
    for steps, nodes in walks:
        x = spec.encode_walk(steps, nodes)
        pts.append(x)
        y = x.copy()
        j = rng.integers(0, spec.num_vars - spec.blocks[1].size)
        y[j] = 1 - y[j]
        pts.append(y)
    nz = spec.blocks[0].size
    for _ in range(extra):
        x = np.zeros(spec.num_vars)
        x[rng.choice(nz, size=rng.integers(1, problem.K + 3), replace=False)] = 1.0
        pts.append(x)
    return pts


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=() if c.id in QUICK else pytest.mark.slow)
                                  for c in CASES])
def test_same_feasible_set_and_optimum_as_the_matrix_builder(case, problems, oracle):
    p = problems(case)
    spec = build_spec(p, "paper-corrected")
    m = build_algebraic(p)
    assert spec.blocks[0].shape == m.z_v.shape and spec.blocks[1].size == m.z_e.size
    rng = np.random.default_rng(0)
    walks = []
    for i, w in enumerate(_enumerate(p)):
        if i % 7 == 0:
            walks.append(([k for k, _ in w], [p.index_of(v) for _, v in w]))
        if len(walks) >= 150:
            break
    agree = feasible = 0
    nz = spec.blocks[0].size
    for x in _points(p, spec, rng, walks):
        x = x.copy()
        z = x[:nz].reshape(m.z_v.shape)
        x[nz:] = (spec.families[0].A[:, :nz] @ x[:nz] > 0.5)          # z_e = what the waypoints see, in both
        m.set_values(z, x[nz:])
        in_spec = spec.violation(x) <= 1e-9
        in_alg = not m.violated()
        assert in_spec == in_alg, (case.id, m.violated(), spec.violation(x))
        agree += 1
        feasible += in_spec
    assert feasible >= len(walks) and agree > feasible          # both feasible and infeasible points were tested
    best, _, _ = oracle(case.id, p)
    value, steps, nodes = m.solve("HIGHS")
    assert value == pytest.approx(best, rel=1e-6, abs=1e-9)
    m.set_walk(steps, nodes)
    assert not m.violated()


def test_a_student_can_read_the_rows():
    p = CASES[0].problem()
    m = build_algebraic(p)
    assert [n.split()[0] for n in m.constraints] == ["(10)", "(11)", "(12)", "(13)", "(14)", "(17)"]
    assert "z_v" in str(m.constraints["(11) one_node_per_step"][0])
