"""Baseline planners flown under the same kinematics as the BILP.

* :class:`APFPlanner`: artificial potential field (the paper's comparison, its
  ref. [15]; Khatib's attractive-potential idea).  The potential of a node is
  ``U(x) = sum_c pc(c) / (|x - c|^2 + l^2)``, the attraction of the remaining
  (drifted) probability mass; the platform moves to the allowed neighbour of
  highest potential.  Being a field, it still points somewhere when no mass is
  within reach, which is why the paper chose it (Sect. 5).
* :class:`GreedyPlanner`: one-step lookahead on the expected detection of the
  imperfect sensor at the next waypoint.
* :class:`PatternPlanner`: IAMSAR parallel track ("sweep") and expanding square,
  as waypoint patterns over the area that the platform pursues on the lattice
  (allowed move closest to the current pattern point).

Every planner returns the next waypoints (lattice ids); the first call may
start anywhere (the paper's free start, s_reloc = M).
"""

from __future__ import annotations

import math

import numpy as np

from .state import MissionState, detection_map, safe_moves


def _cell_centres(sc):
    ny, nx = sc.shape
    xs = (np.arange(nx) + 0.5) * sc.cell_size
    ys = (np.arange(ny) + 0.5) * sc.cell_size
    return np.meshgrid(xs, ys)


class APFPlanner:
    name = "apf"

    def __init__(self, horizon: int = 1) -> None:
        self.horizon = horizon

    def potential(self, state: MissionState, nodes: list[int], steps_ahead: int = 1) -> np.ndarray:
        sc = state.scenario
        pc = sc.map_at(steps_ahead)
        gx, gy = _cell_centres(sc)
        mask = pc > 0
        cx, cy, w = gx[mask], gy[mask], pc[mask]
        lat = state.lattice
        x, y = lat.x[nodes][:, None], lat.y[nodes][:, None]
        return (w[None, :] / ((x - cx[None, :]) ** 2 + (y - cy[None, :]) ** 2 + lat.spacing ** 2)).sum(axis=1)

    def plan(self, state: MissionState, steps: int) -> list[int]:
        opts = _options(state)
        return [opts[int(np.argmax(self.potential(state, opts)))]]


class GreedyPlanner:
    name = "greedy"

    def __init__(self, sensor_range: float | None = None) -> None:
        self.sensor_range = sensor_range

    def _gain(self, state: MissionState, nodes: list[int]) -> np.ndarray:
        sc = state.scenario
        pc = sc.map_at(1)
        lat = state.lattice
        return np.array([(pc * detection_map(sc, (lat.x[v], lat.y[v]), self.sensor_range)).sum() for v in nodes])

    def plan(self, state: MissionState, steps: int) -> list[int]:
        nodes = _options(state)
        return [nodes[int(np.argmax(self._gain(state, nodes)))]]


class PatternPlanner:
    """IAMSAR patterns: ``kind="parallel"`` (track spacing 2 r) or ``kind="square"`` (expanding square)."""

    def __init__(self, kind: str = "parallel", part: tuple[int, int] = (0, 1)) -> None:
        if kind not in ("parallel", "square"):
            raise ValueError(kind)
        i, n = part
        if not 0 <= i < n or (n > 1 and kind != "parallel"):
            raise ValueError(f"part {part} of a {kind} pattern")
        self.kind, self.part = kind, (i, n)
        self.name = "parallel" if kind == "parallel" else "square"
        self.points: list[tuple[float, float]] | None = None
        self.i = 0

    def _pattern(self, state: MissionState) -> list[tuple[float, float]]:
        sc = state.scenario
        w, h = sc.extent
        r = sc.sensor.fov_radius
        pc = sc.prior
        gx, gy = _cell_centres(sc)
        mass = pc.sum()
        cx = float((pc * gx).sum() / mass) if mass > 0 else w / 2
        cy = float((pc * gy).sum() / mass) if mass > 0 else h / 2
        if self.kind == "parallel":
            # IAMSAR places the sweep box on the probable area: here the 2.5-97.5 % mass quantiles
            x0, x1 = _quantiles(pc.sum(axis=0), sc.cell_size)
            y0, y1 = _quantiles(pc.sum(axis=1), sc.cell_size)
            i, n = self.part
            if n > 1:
                # a team splits the box into n strips across the tracks, one per aircraft (IAMSAR: adjacent
                # sub-areas, one search unit each)
                y0, y1 = y0 + i * (y1 - y0) / n, y0 + (i + 1) * (y1 - y0) / n
            track = 2 * r
            ys = np.arange(y0 + track / 2, max(y1, y0 + track), track)
            pts = []
            for i, y in enumerate(ys):
                xs = (x0, x1) if i % 2 == 0 else (x1, x0)
                pts += [(xs[0], float(y)), (xs[1], float(y))]
            return pts
        pts, leg, x, y = [(cx, cy)], 2 * r, cx, cy
        dirs = [(1, 0), (0, 1), (-1, 0), (0, -1)]
        for i in range(60):
            dx, dy = dirs[i % 4]
            x, y = x + dx * leg, y + dy * leg
            pts.append((x, y))
            if i % 2 == 1:
                leg += 2 * r
        return pts

    def plan(self, state: MissionState, steps: int) -> list[int]:
        lat = state.lattice
        if self.points is None:
            self.points = self._pattern(state)
        if state.cur is None:
            v, _ = lat.nearest(*self.points[0])
            return [v]
        x, y = lat.x[state.cur], lat.y[state.cur]
        while self.i < len(self.points) and math.hypot(self.points[self.i][0] - x, self.points[self.i][1] - y) < lat.spacing:
            self.i += 1
        tx, ty = self.points[min(self.i, len(self.points) - 1)]
        opts = _options(state)
        d = [math.hypot(lat.x[v] - tx, lat.y[v] - ty) for v in opts]
        return [opts[int(np.argmin(d))]]


def _options(state: MissionState) -> list[int]:
    """Next nodes: anywhere at the start (s_reloc = M), else the safe kinematic moves; stuck = relocate."""
    if state.cur is not None:
        opts = safe_moves(state.lattice, state.cur, state.heading(), state.fixed_wing)
        if opts:
            return opts
    return list(range(state.lattice.num_nodes))


def _quantiles(marginal: np.ndarray, cell: float, lo: float = 0.025, hi: float = 0.975) -> tuple[float, float]:
    c = np.cumsum(marginal)
    if c[-1] <= 0:
        return 0.0, marginal.size * cell
    c = c / c[-1]
    return float(np.searchsorted(c, lo) * cell), float((np.searchsorted(c, hi) + 1) * cell)
