r"""``paper-corrected`` written a second time, algebraically, in CVXPY: the way a student writes it from the paper.

The matrix builder (:mod:`uavsearch.models.paper`) assembles each family as one Kronecker product of
sparse matrices, fast and solver-neutral.  This module writes the same model as named CVXPY
expressions, one per equation, close to the paper's text (Sect. 3.6)::

    z  = Variable((|T|, |V|), boolean)          # z_v^t
    ze = Variable(|E|, boolean)                 # z_e
    maximize  w @ ze                                                   (9)
    s.t.      sum_k L^k z^k >= ze                                      (10)
              sum_v z^t_v <= 1                    for every t          (11)
              sum_v z^t_v <= sum_v z^{t+1}_v      for every t          (12)
              z^t_v + sum_v' abar_vv' z^{t+1}_v' <= 1                  (13)
              z^{t-1}_v + sum_{v' in N[v]} z^{t+1}_v' <= 1  (fixed wing) (14)
              sum_{k,v} rbar_vk z^k_v == 0                             (15)
              z^0_{v0} == 1, z^{-1}_{v-1} == 1                         (16)
              sum_{k >= 1, v} z^k_v >= 2                               (17)

It is the readable twin, not a backend: ``tests/test_algebraic.py`` checks that it has the same
feasible set (on every walk, on perturbed walks and on random 0/1 points) and the same optimum as
the matrix builder on the conformance cases; docs/solvers.md compares the build times.

>>> from uavsearch.scenario import scattered_instance
>>> from uavsearch.problem import build_problem
>>> m = build_algebraic(build_problem(scattered_instance(0), K=3))
>>> list(m.constraints)
['(10) coverage', '(11) one_node_per_step', '(12) walk_continues', '(13) adjacency', '(14) kinematics', '(17) two_waypoints']
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from .._highs import cvxpy_highs_options, quiet_stdout
from ..problem.problem import SearchProblem
from .paper import paper_times


@dataclass
class AlgebraicModel:
    """The CVXPY problem, its variables and its constraints by equation."""

    problem: SearchProblem
    times: list[int]
    z_v: cp.Variable                     # (|T|, |V|): row t of z_v is time times[t]
    z_e: cp.Variable                     # (|E|,)
    objective: cp.Expression
    constraints: dict[str, list[cp.Constraint]]

    @property
    def cvxpy_problem(self) -> cp.Problem:
        return cp.Problem(cp.Maximize(self.objective), [c for cs in self.constraints.values() for c in cs])

    def set_walk(self, steps: list[int], nodes: list[int]) -> None:
        """Give the variables the values of a walk (model node indices), ``z_e`` = covered."""
        p = self.problem
        z = np.zeros(self.z_v.shape)
        for k, i in zip(steps, nodes):
            z[self.times.index(k), i] = 1.0
        if p.start_nodes is not None:
            prev, v0 = p.start_nodes
            z[self.times.index(0), v0] = 1.0
            if p.fixed_wing:
                z[self.times.index(-1), prev] = 1.0
        self.set_values(z, None)

    def set_values(self, z: np.ndarray, ze: np.ndarray | None) -> None:
        """Set ``z_v`` (and ``z_e``; None: the elements ``z_v`` covers)."""
        self.z_v.value = z
        if ze is None:
            first = self.times.index(1)
            seen = sum(L @ z[first + k] for k, L in enumerate(self.problem.elements.location))
            ze = (np.asarray(seen) > 0.5).astype(float)
        self.z_e.value = ze

    def violated(self, tol: float = 1e-9) -> list[str]:
        """Names of the equations the current values break (empty: feasible)."""
        return [name for name, cs in self.constraints.items() if any(np.max(c.violation()) > tol for c in cs)]

    def solve(self, solver: str = "HIGHS", **kwargs) -> tuple[float, list[int], list[int]]:
        """Solve with a CVXPY solver; returns the optimum and the walk as (steps, model nodes).

        The objective is multiplied by a power of two that brings the total reward near 1 (exact to undo):
        a MIP solver's absolute tolerances would otherwise call every walk optimal on a map of mass 1e-6.
        """
        total = float(np.sum(self.problem.elements.weights))
        scale = 2.0 ** round(-math.log2(total)) if total > 0 and math.isfinite(total) else 1.0
        prob = cp.Problem(cp.Maximize(scale * self.objective), self.cvxpy_problem.constraints)
        if solver == "HIGHS":          # HiGHS's process-wide scheduler and its presolve bug, as in every HiGHS run
            kwargs = {**cvxpy_highs_options(), **kwargs}
        with quiet_stdout(not kwargs.get("verbose", False)):
            prob.solve(solver=solver, **kwargs)
        if prob.status not in ("optimal", "optimal_inaccurate"):
            raise RuntimeError(f"CVXPY returned {prob.status}")
        first = self.times.index(1)
        on = np.argwhere(self.z_v.value[first:] > 0.5)
        return float(prob.value) / scale, [int(k) + 1 for k, _ in on], [int(v) for _, v in on]


def build_algebraic(problem: SearchProblem) -> AlgebraicModel:
    """``paper-corrected`` (eqs. 9-18, closed neighbourhood in (14)) as named CVXPY expressions."""
    K, n = problem.K, problem.n
    times = paper_times(problem)
    at = {t: i for i, t in enumerate(times)}                # time -> row of z
    A = problem.adjacency.astype(float).tocsr()             # a_vv' (a_vv = 1: a rotary wing hovers)
    Abar = sp.csr_matrix(1.0 - A.toarray())                 # abar = 1 - A
    N = A + sp.identity(n, format="csr")                    # closed neighbourhood N[v]
    L = problem.elements.location                           # L^k: (|E|, |V|), l^k_ev
    w = problem.elements.weights

    z = cp.Variable((len(times), n), boolean=True, name="z_v")
    ze = cp.Variable(L[0].shape[0], boolean=True, name="z_e")
    t0 = 0 if problem.start_nodes is not None else 1
    pairs = [t for t in times if t >= t0 and t + 1 in at]              # (12), (13): t and t + 1
    mids = [t for t in times if t - 1 in at and t + 1 in at]           # (14): t - 1 and t + 1

    cons: dict[str, list[cp.Constraint]] = {}
    cons["(10) coverage"] = [sum(L[k - 1] @ z[at[k]] for k in range(1, K + 1)) >= ze]
    cons["(11) one_node_per_step"] = [cp.sum(z, axis=1) <= 1]
    cons["(12) walk_continues"] = [cp.sum(z[at[t]]) <= cp.sum(z[at[t + 1]]) for t in pairs]
    cons["(13) adjacency"] = [z[at[t]] + Abar @ z[at[t + 1]] <= 1 for t in pairs]
    if problem.fixed_wing:
        cons["(14) kinematics"] = [z[at[t - 1]] + N @ z[at[t + 1]] <= 1 for t in mids]
    rbar = ~problem.reach                                   # (K, |V|): not reachable at step k
    if rbar.any():
        cons["(15) relocation"] = [cp.sum(cp.multiply(rbar.astype(float), z[at[1]:])) == 0]
    if problem.start_nodes is not None:
        prev, v0 = problem.start_nodes
        cons["(16) connecting"] = [z[at[0], v0] == 1] + ([z[at[-1], prev] == 1] if problem.fixed_wing else [])
    if K >= 2:
        cons["(17) two_waypoints"] = [cp.sum(z[at[1]:]) >= 2]
    return AlgebraicModel(problem, times, z, ze, w @ ze, cons)
