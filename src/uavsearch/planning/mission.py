"""Mission simulation: the iterative framework with feedback (Sect. 4, Fig. 7).

Each step the map drifts (eq. 1), the platform observes from its waypoint with
the imperfect sensor ``pg = 1 - exp(-W/d)``, and the map is updated by Bayes
with ``B = 1`` (eqs. 4 and 7): it keeps the mass not detected yet, so the
cumulative probability of detection is the sum over steps of
``sum_c pc_k(c) pg_k(o_k, c)`` (eq. 7).

Modes: ``expected`` (no true target: the POD is that sum) and ``sampled`` (a
true target drawn from the prior drifts deterministically; each step it is
detected with probability ``pg`` at its cell; the mission stops at detection).

With a particle cloud as the target model the same loop runs on particle weights
(:mod:`uavsearch.planning.belief`).  A team flies the same loop: one aircraft is a team of one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from ..graphs.lattice import hex_lattice
from ..scenario import Scenario
from .baselines import APFPlanner
from .belief import belief_of
from .state import MissionState

MODES = ("expected", "sampled")


class PODCurve:
    """What a mission's per-step probability of detection gives: the cumulative POD and its total (eq. 7)."""

    p_detect: np.ndarray

    @property
    def cumulative_pod(self) -> np.ndarray:
        return np.cumsum(self.p_detect)

    @property
    def pod(self) -> float:
        return float(self.p_detect.sum())


@dataclass
class MissionResult(PODCurve):
    """A mission flown by one aircraft or a team (a team of one is one aircraft).

    ``tracks[j]`` and ``track_sources[j]`` are aircraft ``j``'s waypoints and where each came from;
    ``positions`` and ``sources`` are aircraft 0's, the fields of a one-aircraft mission."""

    planner: str
    steps: int
    tracks: list                    # per aircraft: per step (x, y) of the waypoint, or None while relocating
    p_detect: np.ndarray            # per step: the probability of detecting at that step (eq. 7 term), team together
    track_sources: list             # per aircraft: per step, which planner chose the waypoint
    maps: list = field(default_factory=list)  # per step: the unnormalised map after the observations (keep_maps)
    detected_at: int | None = None  # sampled mode
    target_cells: list | None = None
    stage_log: list = field(default_factory=list)
    final_map: np.ndarray | None = None   # the mass not detected at the end (unnormalised)

    @property
    def aircraft(self) -> int:
        return len(self.tracks)

    @property
    def positions(self) -> list:
        """Aircraft 0's track."""
        return self.tracks[0]

    @property
    def sources(self) -> list:
        """Where aircraft 0's waypoints came from."""
        return self.track_sources[0]

    @property
    def fallbacks(self) -> int:
        """Waypoints (of every aircraft) that came from the fallback planner, not from the planner flown."""
        return sum("fallback" in s for src in self.track_sources for s in src)

    def to_dict(self) -> dict:
        """The ``simulate --json`` object of one planner's mission (``positions``: aircraft 0's track for one
        aircraft, every track for a team, as before; ``tracks`` always)."""
        return {"planner": self.planner, "pod": self.pod, "steps": self.steps, "detected_at": self.detected_at,
                "cumulative_pod": self.cumulative_pod.tolist(),
                "positions": self.positions if self.aircraft == 1 else self.tracks, "tracks": self.tracks,
                "stages": self.stage_log}

    def of_aircraft(self, j: int) -> MissionResult:
        """Aircraft ``j``'s mission as a one-aircraft result (for its mission file, map or figure)."""
        if self.aircraft == 1:
            return self
        return replace(self, planner=f"{self.planner} aircraft {j + 1}", tracks=[self.tracks[j]],
                       track_sources=[self.track_sources[j]])


def missions_text(results: list[MissionResult], header: str, mode: str) -> str:
    """A header and one line per planner flown: its cumulative POS (the paper's cumulative POD), detection and APF fallback steps."""
    lines = [header]
    width = max([8] + [len(r.planner) for r in results])
    for r in results:
        extra = ""
        if mode == "sampled":
            extra = (f", target detected at step {r.detected_at}" if r.detected_at is not None
                     else ", target not detected")
        fb = r.fallbacks
        lines.append(f"{r.planner:{width}s} cumulative POS {r.pod:.4f}{extra}"
                     + (f" ({fb} APF fallback steps)" if fb else ""))
    return "\n".join(lines)


class _TeamOfOne:
    """A one-aircraft planner asked the way a team planner is: a list of states in, a list of plans out."""

    def __init__(self, planner) -> None:
        self.planner = planner
        self.name = planner.name

    @property
    def log(self) -> list:
        return list(getattr(self.planner, "log", []))

    def plan(self, states: list[MissionState], steps: int) -> list:
        return [self.planner.plan(states[0], steps)]


def simulate(scenario: Scenario, planner, steps: int, mode: str = "expected", seed: int = 0,
             fallback=None, keep_maps: bool = False, sensor_range: float | None = None,
             platforms: list | None = None) -> MissionResult:
    """Fly ``steps`` steps with ``planner``; see the module docstring.

    ``platforms`` (default: the scenario's one) makes a team: ``planner`` is then a team planner
    (:mod:`uavsearch.planning.team_planners`, ``team = True``), asked every stage for one plan per aircraft.
    Every step the map drifts once and each aircraft's glimpse updates it in turn (Bayes with independent
    glimpses), so mass two aircraft see is found once; all the aircraft replan when the first plan runs out.
    A plan is a list of lattice ids (one per step) or of ``(steps from now, lattice id)``; an empty plan
    flies the fallback (APF) one step, logged as a fallback.
    ``sensor_range`` truncates the feedback sensor (default: the FOV radius; ``inf`` for the bare
    ``1 - exp(-W/d)``).
    """
    from .. import validate
    from ..defaults import MAX_MISSION_STEPS
    from ..scenario import Platform, Scenario

    validate.instance("scenario", scenario, Scenario, "a Scenario")
    if not (callable(getattr(planner, "plan", None)) and isinstance(getattr(planner, "name", None), str)):
        raise InputError("planner", type(planner).__name__, "must be a planner (make_planner(...))")
    steps = validate.integer("steps", steps, 1, MAX_MISSION_STEPS)
    mode = validate.choice("mode", mode, MODES)
    seed = validate.integer("seed", seed, 0)
    keep_maps = validate.boolean("keep_maps", keep_maps)
    sensor_range = validate.number("sensor_range", sensor_range, 0, lo_open=True, finite=False, allow_none=True)
    platforms = [scenario.platform] if platforms is None else validate.sequence(
        "platforms", platforms, lambda f, v: validate.instance(f, v, Platform, "a Platform"), min_len=0)
    n = len(platforms)
    if n == 0:
        raise InputError("platforms", platforms, "a mission needs at least one aircraft")
    if not getattr(planner, "team", False):
        if n > 1:
            from .team_planners import TEAM_PLANNERS

            raise InputError("planner", planner.name, f"plans one aircraft; a team of {n} flies one of "
                                                      f"{', '.join(TEAM_PLANNERS)}")
        planner = _TeamOfOne(planner)
    fallback = fallback or APFPlanner()
    lattices = [hex_lattice(*scenario.extent, p.spacing) for p in platforms]
    states = [MissionState(scenario if p is scenario.platform else scenario.replace(platform=p), lat, 0)
              for p, lat in zip(platforms, lattices)]
    belief = belief_of(scenario, sensor_range)
    rng = np.random.default_rng(seed)
    target = belief.draw_target(rng) if mode == "sampled" else None
    tracks: list = [[] for _ in range(n)]
    sources: list = [[] for _ in range(n)]
    last_t: list[int | None] = [None] * n
    p_det, maps, cells = [], [], []
    detected_at = None
    t = 0
    while t < steps and detected_at is None:
        plans = list(planner.plan(states, steps - t))
        names = [planner.name] * n
        for j, plan in enumerate(plans):
            if not plan:
                plan, names[j] = fallback.plan(states[j], steps - t), f"{fallback.name} (fallback)"
            # node ids, one per step, or (steps from now, node) pairs
            plans[j] = list(plan) if isinstance(plan[0], tuple) else [(i + 1, w) for i, w in enumerate(plan)]
        by_step = [dict(plan) for plan in plans]
        length = max(1, min(max(d) for d in by_step))     # every aircraft replans when the first plan runs out
        t0 = t
        while t < min(t0 + length, steps) and detected_at is None:
            t += 1
            belief.advance()
            if target is not None:
                target = belief.move_target(target)
            p_step = 0.0
            for j in range(n):
                node = by_step[j].get(t - t0)
                if node is None:            # relocating (or not started yet): no observation
                    tracks[j].append(None)
                    sources[j].append("relocation")
                    continue
                lat = lattices[j]
                xy = (float(lat.x[node]), float(lat.y[node]))
                p, pg = belief.observe(xy)
                p_step += p
                if target is not None and detected_at is None and belief.detects(target, pg, rng):
                    detected_at = t
                tracks[j].append(xy)
                sources[j].append(names[j])
                # after a relocation the previous waypoint is no kinematic predecessor
                linked = last_t[j] is not None and last_t[j] == t - 1
                states[j].prev, states[j].cur = (states[j].cur if linked else None), int(node)
                last_t[j] = t
            p_det.append(p_step)
            cells.append(target)
            if keep_maps:
                maps.append(belief.map())
        now = belief.scenario_now()
        for j, s in enumerate(states):
            s.t = t
            s.scenario = now if n == 1 else now.replace(platform=platforms[j])
    return MissionResult(planner=planner.name, steps=t, tracks=tracks, p_detect=np.array(p_det),
                         track_sources=sources, maps=maps, detected_at=detected_at,
                         target_cells=cells if mode == "sampled" else None, stage_log=planner.log,
                         final_map=belief.map())
