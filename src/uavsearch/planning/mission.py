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
(:mod:`uavsearch.planning.belief`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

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
    planner: str
    steps: int
    positions: list                 # per step: (x, y) of the waypoint, or None while relocating
    p_detect: np.ndarray            # per step: probability of detecting at that step (eq. 7 term)
    sources: list                   # per step: which planner chose the waypoint
    maps: list = field(default_factory=list)  # per step: the unnormalised map after the observation
    detected_at: int | None = None  # sampled mode
    target_cells: list | None = None
    stage_log: list = field(default_factory=list)

    @property
    def fallbacks(self) -> int:
        """Steps whose waypoint came from the fallback planner, not from the planner flown."""
        return sum("fallback" in s for s in self.sources)


def simulate(scenario: Scenario, planner, steps: int, mode: str = "expected", seed: int = 0,
             fallback=None, keep_maps: bool = False, sensor_range: float | None = None) -> MissionResult:
    """Fly ``steps`` steps with ``planner``; see the module docstring.

    ``sensor_range`` truncates the feedback sensor (default: the FOV radius; ``inf`` for the bare
    ``1 - exp(-W/d)``).
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise InputError("steps", steps, "the mission length must be an integer >= 1")
    if mode not in MODES:
        raise InputError("mode", mode, f"must be one of {', '.join(MODES)}")
    fallback = fallback or APFPlanner()
    lat = hex_lattice(*scenario.extent, scenario.platform.spacing)
    belief = belief_of(scenario, sensor_range)
    state = MissionState(scenario, lat, 0)
    rng = np.random.default_rng(seed)
    target = belief.draw_target(rng) if mode == "sampled" else None
    positions, p_det, sources, maps, cells = [], [], [], [], []
    detected_at = None
    t = 0
    last_waypoint_t = None
    while t < steps and detected_at is None:
        plan, source = planner.plan(state, steps - t), planner.name
        if not plan:
            plan, source = fallback.plan(state, steps - t), f"{fallback.name} (fallback)"
            plan = [(1, v) for v in plan]
        elif not isinstance(plan[0], tuple):
            plan = [(1, v) for v in plan]
        t0 = t
        for dt, node in plan:
            while t < t0 + dt and t < steps:
                t += 1
                belief.advance()
                if target is not None:
                    target = belief.move_target(target)
                here = t == t0 + dt
                if here:
                    xy = (float(lat.x[node]), float(lat.y[node]))
                    p, pg = belief.observe(xy)
                    if target is not None and belief.detects(target, pg, rng):
                        detected_at = t
                    positions.append(xy)
                    # after a relocation the previous waypoint is no kinematic predecessor
                    linked = last_waypoint_t is not None and last_waypoint_t == t - 1
                    state.prev, state.cur = (state.cur if linked else None), int(node)
                    last_waypoint_t = t
                else:  # relocating: no observation
                    p = 0.0
                    positions.append(None)
                p_det.append(p)
                sources.append(source if here else "relocation")
                cells.append(target)
                if keep_maps:
                    maps.append(belief.map())
                if detected_at is not None:
                    break
            if t >= steps or detected_at is not None:
                break
        state.t = t
        state.scenario = belief.scenario_now()
    return MissionResult(planner=planner.name, steps=t, positions=positions, p_detect=np.array(p_det),
                         sources=sources, maps=maps, detected_at=detected_at,
                         target_cells=cells if mode == "sampled" else None,
                         stage_log=list(getattr(planner, "log", [])))
