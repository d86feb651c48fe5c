"""A team's mission: several aircraft fly the receding-horizon framework (Sect. 4) over one map.

Every step the map drifts once and each aircraft observes from its waypoint; the Bayes updates
(eqs. 4, 7) are applied one after the other, so the step's probability of detection is what the
team's glimpses find together (an element two aircraft see is not counted twice).  Each aircraft has
its own lattice state (last two waypoints) and replans from it.

Team planners return, for each aircraft, the next waypoints as ``[(steps from now, lattice id), ...]``
(or None: that aircraft flies one APF step, logged as a fallback):

* :class:`JointPlanner`: the joint K-step plan (:func:`uavsearch.solvers.team.solve_team`; ``bnb`` by
  default, any MILP backend, or ``sequential`` for the one-aircraft-at-a-time heuristic), each aircraft
  starting from its own last two waypoints, with separation; a stage that has no separated plan (two
  aircraft at the map's edge with one node to go on to) is planned without it and logged so;
* :class:`IndependentPlanner`: each aircraft plans alone (the single-aircraft BILP on the shared map),
  as if the others were not there: the baseline a joint plan must beat;
* :class:`SplitPatternPlanner`: IAMSAR parallel tracks, the sweep box split into one strip per aircraft.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..graphs.lattice import hex_lattice
from .baselines import APFPlanner, PatternPlanner
from .belief import belief_of
from .bilp import BILPPlanner, restart, stage_start
from .mission import MODES, PODCurve
from .state import MissionState


@dataclass
class TeamMissionResult(PODCurve):
    planner: str
    steps: int
    positions: list                  # per aircraft: per step (x, y) or None (relocating, or not started)
    p_detect: np.ndarray             # per step: the team's probability of detecting at that step
    sources: list                    # per aircraft: per step, which planner chose the waypoint
    detected_at: int | None = None
    stage_log: list = field(default_factory=list)
    final_map: np.ndarray | None = None   # the mass not detected at the end (unnormalised)

    @property
    def fallbacks(self) -> int:
        return sum("fallback" in s for src in self.sources for s in src)


class JointPlanner:
    """The team's joint K-step plan each stage, from each aircraft's last two waypoints."""

    def __init__(self, K: int, solver: str = "bnb", formulation: str = "paper-corrected",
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
        from ..solvers import SolveOptions
        from ..solvers.team import solve_team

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
        r = solve_team(team, self.solver, self.formulation, options)
        separated = team.separation
        if r.walks is None and team.separation:
            # e.g. two aircraft whose only way on from the map's edge is one node: this stage is planned without
            # separation (the aircraft keep apart by altitude), and the log says so
            team = build_team(sc, platforms, self.K, starts, self.tau, self.dilated, separation=False)
            r, separated = solve_team(team, self.solver, self.formulation, options), False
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

    def __init__(self, n: int) -> None:
        self.planners = [PatternPlanner("parallel", part=(j, n)) for j in range(n)]
        self.log: list[dict] = []

    def plan(self, states: list[MissionState], steps: int):
        return [[(1, v) for v in p.plan(s, steps)] for p, s in zip(self.planners, states)]


def simulate_team(scenario, platforms, planner, steps: int, mode: str = "expected", seed: int = 0,
                  sensor_range: float | None = None) -> TeamMissionResult:
    """Fly ``steps`` steps with a team planner; see the module docstring."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise InputError("steps", steps, "the mission length must be an integer >= 1")
    if mode not in MODES:
        raise InputError("mode", mode, f"must be one of {', '.join(MODES)}")
    platforms = list(platforms)
    n = len(platforms)
    lattices = [hex_lattice(*scenario.extent, p.spacing) for p in platforms]
    states = [MissionState(scenario.replace(platform=p), lat, 0) for p, lat in zip(platforms, lattices)]
    belief = belief_of(scenario, sensor_range)
    fallback = APFPlanner()
    rng = np.random.default_rng(seed)
    target = belief.draw_target(rng) if mode == "sampled" else None
    positions = [[] for _ in range(n)]
    sources = [[] for _ in range(n)]
    last_t: list[int | None] = [None] * n
    p_det: list[float] = []
    detected_at = None
    t = 0
    while t < steps and detected_at is None:
        plans = planner.plan(states, steps - t)
        srcs = [planner.name] * n
        for j, plan in enumerate(plans):
            if not plan:
                plans[j] = [(1, v) for v in fallback.plan(states[j], steps - t)]
                srcs[j] = f"{fallback.name} (fallback)"
        by_step = [dict(plan) for plan in plans]
        length = max(1, min(max(d) for d in by_step))     # replan together when the first plan runs out
        t0 = t
        while t < min(t0 + length, steps) and detected_at is None:
            t += 1
            belief.advance()
            if target is not None:
                target = belief.move_target(target)
            p_step = 0.0
            for j in range(n):
                node = by_step[j].get(t - t0)
                if node is None:
                    positions[j].append(None)
                    sources[j].append("relocation" if states[j].cur is not None else "not started")
                    continue
                lat = lattices[j]
                xy = (float(lat.x[node]), float(lat.y[node]))
                p, pg = belief.observe(xy)
                p_step += p
                if target is not None and detected_at is None and belief.detects(target, pg, rng):
                    detected_at = t
                positions[j].append(xy)
                sources[j].append(srcs[j])
                linked = last_t[j] is not None and last_t[j] == t - 1
                states[j].prev, states[j].cur = (states[j].cur if linked else None), int(node)
                last_t[j] = t
            p_det.append(p_step)
        now = belief.scenario_now()
        for j, s in enumerate(states):
            s.t = t
            s.scenario = now.replace(platform=platforms[j])
    return TeamMissionResult(planner=planner.name, steps=t, positions=positions, p_detect=np.array(p_det),
                             sources=sources, detected_at=detected_at, stage_log=list(getattr(planner, "log", [])),
                             final_map=belief.map())


def aircraft_track(result: TeamMissionResult, j: int):
    """Aircraft ``j``'s flown track as a one-aircraft view (``positions`` per step) for mission files."""
    from types import SimpleNamespace

    return SimpleNamespace(positions=result.positions[j], planner=f"{result.planner} aircraft {j + 1}")
