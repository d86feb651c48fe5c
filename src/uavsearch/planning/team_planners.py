"""Team planners: what several aircraft fly in the mission loop of :func:`uavsearch.planning.simulate`.

The loop is the one-aircraft loop (a single aircraft is a team of one): every step the map drifts
once and each aircraft observes from its waypoint; the Bayes updates (eqs. 4, 7) are applied one
after the other, so the step's probability of detection is what the team's glimpses find together
(an element two aircraft see is not counted twice).  Each aircraft has its own lattice state (last
two waypoints) and replans from it.

Team planners (``team = True``) return, for each aircraft, the next waypoints as ``[(steps from now, lattice id), ...]``
(or None: that aircraft flies one APF step, logged as a fallback):

* :class:`JointPlanner`: the joint K-step plan (:func:`uavsearch.solvers.solve` on a team; ``bnb`` by
  default, any MILP backend, or ``sequential`` for the one-aircraft-at-a-time heuristic), each aircraft
  starting from its own last two waypoints, with separation; a stage that has no separated plan (two
  aircraft at the map's edge with one node to go on to) is planned without it and logged so;
* :class:`IndependentPlanner`: each aircraft plans alone (the single-aircraft BILP on the shared map),
  as if the others were not there: the baseline a joint plan must beat;
* :class:`SplitPatternPlanner`: IAMSAR parallel tracks, the sweep box split into one strip per aircraft.
"""

from __future__ import annotations

from ..defaults import DEFAULT_FORMULATION
from ..errors import InputError
from .baselines import PatternPlanner
from .bilp import BILPPlanner, restart, stage_start
from .state import MissionState

#: the planners a team flies (``bilp`` is ``joint``; ``parallel`` and ``sweep`` are ``parallel-split``)
TEAM_PLANNERS = ("joint", "sequential", "independent", "parallel-split")


class JointPlanner:
    """The team's joint K-step plan each stage, from each aircraft's last two waypoints."""

    team = True

    def __init__(self, K: int, solver: str = "bnb", formulation: str = DEFAULT_FORMULATION,
                 seconds_per_step: float = 20.0, tau: float = 1e-4, separation: bool = True,
                 dilated: bool = True) -> None:
        if isinstance(K, bool) or not isinstance(K, int) or K < 2:
            raise InputError("K", K, "a team's lookahead must be an integer >= 2")
        self.K, self.solver, self.formulation = K, solver, formulation
        self.seconds_per_step, self.tau, self.separation, self.dilated = seconds_per_step, tau, separation, dilated
        self.name = "sequential" if solver == "sequential" else "joint"
        self.log: list[dict] = []

    def plan(self, states: list[MissionState], steps: int):
        from ..problem.team import build_team
        from ..solvers import SolveOptions, solve

        sc = states[0].scenario
        platforms = [s.scenario.platform for s in states]
        starts = [stage_start(s) for s in states]
        try:
            team = build_team(sc, platforms, self.K, starts, self.tau, self.dilated, self.separation)
        except InputError:
            # an aircraft cannot continue from its last two waypoints: every aircraft relocates from where it is
            starts = [restart(s) for s in states]
            try:
                team = build_team(sc, platforms, self.K, starts, self.tau, self.dilated, self.separation)
            except InputError:
                return [None] * len(states)
        options = SolveOptions(time_limit=self.K * self.seconds_per_step)
        r = solve(team, self.solver, self.formulation, options)
        separated = team.separation
        if r.walks is None and team.separation:
            # e.g. two aircraft whose only way on from the map's edge is one node: this stage is planned without
            # separation (the aircraft keep apart by altitude), and the log says so
            team = build_team(sc, platforms, self.K, starts, self.tau, self.dilated, separation=False)
            r, separated = solve(team, self.solver, self.formulation, options), False
        self.log.append({"t": states[0].t, "starts": [s.describe() for s in starts], "status": r.status.value,
                         "objective": r.objective, "bound": r.bound, "solve_seconds": r.solve_seconds,
                         "nodes": r.nodes, "sequential_objective": r.extra.get("sequential_objective"),
                         "separation": separated})
        if r.walks is None:
            return [None] * len(states)
        return [[(m.time_offset + w.k, w.node) for w in walk.waypoints] for m, walk in zip(team.members, r.walks)]


class IndependentPlanner:
    """Each aircraft plans alone with the single-aircraft BILP on the shared map."""

    name = "independent"
    team = True

    def __init__(self, K: int, n: int, **kw) -> None:
        self.planners = [BILPPlanner(K, **kw) for _ in range(n)]

    @property
    def log(self) -> list[dict]:
        return [dict(g, aircraft=j + 1) for j, p in enumerate(self.planners) for g in p.log]

    def plan(self, states: list[MissionState], steps: int):
        return [p.plan(s, steps) for p, s in zip(self.planners, states)]


class SplitPatternPlanner:
    """IAMSAR parallel tracks with the sweep box split into one strip per aircraft."""

    name = "parallel-split"
    team = True

    def __init__(self, n: int) -> None:
        self.planners = [PatternPlanner("parallel", part=(j, n)) for j in range(n)]
        self.log: list[dict] = []

    def plan(self, states: list[MissionState], steps: int):
        return [[(1, v) for v in p.plan(s, steps)] for p, s in zip(self.planners, states)]
