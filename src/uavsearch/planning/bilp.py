"""The paper's planner in the iterative framework (Sect. 4): plan K steps, fly them, replan.

Each stage builds the K-step problem on the current (unnormalised) map: the
first stage from a free start (s_reloc = M, Sect. 5.1) or by relocation from
the launch point; later stages continue from the last two waypoints
(connecting constraints 16-17).  When no feasible walk continues from there
(nothing worth finding within reach in the reduced graph), the stage relocates
from the current position at ``s_reloc`` (reachability R, eq. 15).  The solver
gets the stage's compute budget (default the paper's 20 s per step of flight,
K x 20 s); if it returns no walk, the stage falls back to APF.
"""

from __future__ import annotations

import math

from ..defaults import DEFAULT_FORMULATION
from ..errors import InputError
from ..models import for_formulation
from ..problem import FreeStart, Relocation, StartState, build_problem, walk_objective
from ..solvers import SolveOptions, Status, solve
from ..native.search import greedy_walk
from .state import MissionState


def stage_start(state: MissionState, launch: tuple[float, float] | None = None):
    """How a stage begins: free (or relocating from ``launch``) before the first waypoint, else from the last two
    waypoints (a start state; a fixed wing without a heading relocates from where it is)."""
    lat = state.lattice
    if state.cur is None:
        if launch is None or math.isinf(state.scenario.platform.relocation_speed):
            return FreeStart()
        return Relocation(*launch)
    x, y = float(lat.x[state.cur]), float(lat.y[state.cur])
    h = state.heading()
    if state.fixed_wing and h is None:
        return Relocation(x, y)
    return StartState(x, y, 60.0 * (h or 0))


def restart(state: MissionState):
    """The start of a stage that cannot continue from the last two waypoints: relocate from where it is."""
    lat = state.lattice
    if state.cur is None or math.isinf(state.scenario.platform.relocation_speed):
        return FreeStart()
    return Relocation(float(lat.x[state.cur]), float(lat.y[state.cur]))


class BILPPlanner:
    name = "bilp"

    def __init__(self, K: int, solver: str = "bnb", formulation: str = DEFAULT_FORMULATION,
                 seconds_per_step: float = 20.0, tau: float = 1e-4, launch: tuple[float, float] | None = None,
                 dilated: bool = True) -> None:
        if isinstance(K, bool) or not isinstance(K, int) or K < 1:
            raise InputError("K", K, "the lookahead must be an integer >= 1")
        self.K, self.solver, self.formulation = K, solver, formulation
        self.seconds_per_step, self.tau, self.launch = seconds_per_step, tau, launch
        self.dilated = dilated
        self.log: list[dict] = []

    def _start(self, state: MissionState):
        return stage_start(state, self.launch)

    def plan(self, state: MissionState, steps: int) -> list[tuple[int, int]] | None:
        """``[(steps from now, lattice id), ...]`` for the next stage, or None (use the fallback)."""
        start = self._start(state)
        relocated = False
        try:
            problem = build_problem(state.scenario, self.K, start, self.tau, self.dilated)
        except InputError:
            if state.cur is None:
                return None
            start = restart(state)
            relocated = True
            try:
                problem = build_problem(state.scenario, self.K, start, self.tau, self.dilated)
            except InputError:
                return None
        budget = self.K * self.seconds_per_step
        r = solve(problem, self.solver, self.formulation, SolveOptions(time_limit=budget))
        walk, value, source = r.walk, r.objective, "solver optimum" if r.status == Status.OPTIMAL else "solver incumbent"
        # the greedy walk of the same stage: the floor every stage's plan must reach (it is logged, and a
        # walk that is not proved optimal is replaced by it when it is better)
        g = greedy_walk(for_formulation(problem, self.formulation))
        gv = walk_objective(problem, g) if g is not None else None
        if r.status != Status.OPTIMAL and g is not None and (walk is None or value is None or gv > value):
            walk, value, source = g, gv, "greedy (better than the solver's walk)"
        self.log.append({"t": state.t, "start": start.describe(), "relocated": relocated, "status": r.status.value,
                         "termination": r.termination.value, "objective": value, "solver_objective": r.objective,
                         "plan_source": source, "solve_seconds": r.solve_seconds, "greedy_objective": gv})
        if walk is None:
            return None
        return [(problem.time_offset + w.k, w.node) for w in walk.waypoints]
