"""What a planner sees at the start of a stage, and the kinematics every planner obeys."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..graphs.lattice import HexLattice, heading_between
from ..problem.kinematics import next_headings
from ..scenario import Scenario


@dataclass
class MissionState:
    """The unnormalised map now (``scenario.prior``: mass not yet detected), time, and the last two waypoints."""

    scenario: Scenario
    lattice: HexLattice
    t: int
    prev: int | None = None   # lattice id of v_-1
    cur: int | None = None    # lattice id of v_0 (None before the first waypoint)

    @property
    def fixed_wing(self) -> bool:
        return self.scenario.platform.is_fixed_wing

    def heading(self) -> int | None:
        """Heading of the last step, or None (no step yet, a hover, or a relocation in between)."""
        if self.prev is None or self.cur is None or self.prev == self.cur:
            return None
        return heading_between(self.lattice, self.prev, self.cur)


def allowed_moves(lattice: HexLattice, cur: int, heading: int | None, fixed_wing: bool) -> list[int]:
    """Lattice nodes the platform may fly to next (same rules as the BILP: Figs. 1-2)."""
    nbr = lattice.neighbours()[cur]
    if not fixed_wing:
        return [int(v) for v in nbr if v >= 0] + [cur]
    return [int(nbr[h]) for h in next_headings(heading) if nbr[h] >= 0]


def safe_moves(lattice: HexLattice, cur: int, heading: int | None, fixed_wing: bool, depth: int = 4) -> list[int]:
    """Allowed moves after which the platform can still fly ``depth`` more steps (a fixed wing cannot stop)."""
    def alive(v: int, h: int | None, d: int) -> bool:
        if d == 0:
            return True
        return any(alive(w, heading_between(lattice, v, w), d - 1) for w in allowed_moves(lattice, v, h, fixed_wing))

    moves = allowed_moves(lattice, cur, heading, fixed_wing)
    if not fixed_wing:
        return moves
    ok = [m for m in moves if alive(m, heading_between(lattice, cur, m), depth)]
    return ok or moves


def detection_map(scenario: Scenario, xy: tuple[float, float], sensor_range: float | None = None) -> np.ndarray:
    """The imperfect sensor's glimpse probability ``1 - exp(-W/d)`` (eq. 2, Sect. 5.1), zero beyond ``sensor_range``.

    The default range is the FOV radius: untruncated, the ``1/d`` tail lets every cell of the area be
    observed from anywhere (see docs/decisions.md).
    """
    from ..scenario import glimpse_map

    rng = scenario.sensor.fov_radius if sensor_range is None else sensor_range
    return glimpse_map(scenario.shape, scenario.cell_size, xy, scenario.sensor, rng)
