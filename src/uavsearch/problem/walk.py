"""Walks: the planner's output, their feasibility check and their coverage."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..graphs.lattice import HEADINGS_DEG
from .kinematics import NO_HEADING


@dataclass(frozen=True)
class Waypoint:
    k: int                      # planning step 1..K
    node: int                   # lattice id
    x: float
    y: float
    heading_deg: float | None   # heading of the step into this waypoint; None at a free first waypoint or a hover


@dataclass(frozen=True)
class Walk:
    waypoints: tuple[Waypoint, ...]

    @property
    def steps(self) -> list[int]:
        return [w.k for w in self.waypoints]

    @property
    def nodes(self) -> list[int]:
        return [w.node for w in self.waypoints]

    def __len__(self) -> int:
        return len(self.waypoints)

    def to_list(self) -> list[dict]:
        return [asdict(w) for w in self.waypoints]

    def format(self, geo=None) -> str:
        """One line per waypoint: model coordinates and the lattice heading (degrees counter-clockwise from
        east, the paper's convention), or with a :class:`~uavsearch.scenario.geo.GeoReference` latitude,
        longitude, true bearing (degrees clockwise from north), altitude and time since the stage began."""
        parts = []
        for w in self.waypoints:
            if geo is None:
                h = "-" if w.heading_deg is None else f"{w.heading_deg:.0f}"
                parts.append(f"k={w.k} ({w.x:.2f}, {w.y:.2f}) hdg {h}")
                continue
            from ..scenario.geo import format_latlon

            lon, lat = geo.to_lonlat(w.x, w.y)
            b = self.bearing(w, geo)
            bearing = "---" if b is None else f"{b:05.1f}"
            parts.append(f"k={w.k} {format_latlon(float(lat), float(lon))} bearing {bearing} deg  alt {geo.altitude_m:g} m  "
                         f"t=+{w.k * geo.step_seconds:.1f} s")
        return "\n".join(parts)

    @staticmethod
    def bearing(w: Waypoint, geo) -> float | None:
        """True bearing of the aircraft arriving at ``w`` (the local direction of its last step), or None."""
        if w.heading_deg is None:
            return None
        h = np.radians(w.heading_deg)
        eps = 1e-3
        return geo.bearing((w.x - eps * np.cos(h), w.y - eps * np.sin(h)), (w.x, w.y))


def make_walk(problem, steps: list[int], model_nodes: list[int]) -> Walk:
    """A :class:`Walk` from planning steps and model node indices."""
    lat, S = problem.lattice, problem.structure
    prev = None
    if problem.start_nodes is not None and steps and steps[0] == 1:
        prev = int(problem.start_nodes[1])
    out = []
    for k, i in zip(steps, model_nodes):
        h = None if prev is None else S.step_heading(prev, int(i))   # None: first waypoint, hover or a jump
        v = int(problem.nodes[i])
        out.append(Waypoint(k=int(k), node=v, x=float(lat.x[v]), y=float(lat.y[v]),
                            heading_deg=None if h is None else float(HEADINGS_DEG[h])))
        prev = int(i)
    return Walk(tuple(out))


def model_path(problem, walk: Walk) -> list[int]:
    return [problem.index_of(v) for v in walk.nodes]


@dataclass(frozen=True)
class RuleBreak:
    """One way a walk breaks the model, as a student reads it: the sentence (``text``: the step, the coordinates,
    the rule and the paper's equation), the equation (``equation``: "12" to "17"), the move it is in (from step
    ``step`` to ``step + 1``; the step itself for a node; None for a rule of the whole walk) and its ``points`` in
    model coordinates (the move's two ends, or the node at fault) for a figure to mark."""

    text: str
    equation: str
    step: int | None = None
    points: tuple[tuple[float, float], ...] = ()

    def __str__(self) -> str:
        return self.text


def check_walk(problem, walk: Walk) -> list[str]:
    """Every way ``walk`` breaks the rules of :mod:`uavsearch.problem.kinematics` under the problem's turn rule
    (``problem.turns``), one sentence each; empty if feasible.  :func:`rule_breaks` gives the same findings with
    their step and coordinates."""
    return [b.text for b in rule_breaks(problem, walk)]


def rule_breaks(problem, walk: Walk) -> list[RuleBreak]:
    """:func:`check_walk`'s findings as :class:`RuleBreak` records (what a figure marks)."""
    if len(walk) == 0:
        return [RuleBreak("the walk is empty", "12")]
    errs: list[RuleBreak] = []
    steps = walk.steps
    if steps != list(range(steps[0], steps[0] + len(steps))):
        errs.append(RuleBreak(f"steps {steps} are not consecutive (eq. 12)", "12"))
    if steps[-1] != problem.K:
        last = walk.waypoints[-1]
        errs.append(RuleBreak(f"the walk ends at step {steps[-1]}, not K={problem.K} (eq. 12)", "12", steps[-1],
                              ((last.x, last.y),)))
    if problem.K >= 2 and len(walk) < 2:
        errs.append(RuleBreak("fewer than two waypoints (eq. 17)", "17"))
    try:
        path = model_path(problem, walk)
    except KeyError as exc:
        return errs + [RuleBreak(f"node {exc.args[0]} is not in the reduced graph (eq. 15)", "15")]
    S = problem.structure
    for k, i in zip(steps, path):
        if not (1 <= k <= problem.K) or not problem.reach[k - 1, i]:
            x, y = _xy(problem, i)
            errs.append(RuleBreak(f"step {k}: ({x:.4g}, {y:.4g}) (node {problem.nodes[i]}) is not reachable at "
                                  f"step {k} (eq. 15)", "15", k, ((x, y),)))
    if problem.start_nodes is not None:
        if steps[0] != 1:
            errs.append(RuleBreak("with a start state the walk must begin at step 1 (eqs. 12, 16)", "16"))
        state, moves = (problem.start_nodes[1], S.start[1] if S.fixed_wing else 0), path
    else:
        state, moves = (path[0], NO_HEADING), path[1:]
    for n, j in enumerate(moves):
        options = {m[0]: m for m in S.moves(*state)}
        if j not in options:
            k = n if problem.start_nodes is not None else steps[0] + n      # the move from step k to k + 1
            errs.append(_broken_move(problem, k, state[0], j, _came_from(problem, path, n), problem.turns))
            state = (j, NO_HEADING)
        else:
            state = options[j]
    return errs


def _xy(problem, i) -> tuple[float, float]:
    lat, v = problem.lattice, problem.nodes[i]
    return float(lat.x[v]), float(lat.y[v])


def _came_from(problem, path, n):
    """Where the aircraft was one step before the origin of the ``n``-th move (its heading), or None."""
    if problem.start_nodes is None:                     # moves are path[1:]: move n leaves path[n]
        return _xy(problem, path[n - 1]) if n >= 1 else None
    if n >= 2:                                          # moves are path: move n leaves path[n - 1]
        return _xy(problem, path[n - 2])
    v0 = problem.start_nodes[1]
    if n == 1:
        return _xy(problem, v0)
    if not problem.structure.fixed_wing:
        return None
    from ..graphs.lattice import DIRECTIONS, ROW_HEIGHT

    dq, dr = DIRECTIONS[problem.structure.start[1]]     # the start heading: the direction it flies in along
    x0, y0 = _xy(problem, v0)
    sp = problem.lattice.spacing
    return x0 - sp * (dq + 0.5 * dr), y0 - sp * ROW_HEIGHT * dr


def _broken_move(problem, k: int, i: int, j: int, prev, turns) -> RuleBreak:
    """The move from step ``k`` to ``k + 1`` as a student reads it: the step, the coordinates, the rule and the
    paper's equation it breaks (adjacency, eq. 13; the turn rule of a fixed wing, eq. 14)."""
    import math

    (x0, y0), (x1, y1) = _xy(problem, i), _xy(problem, j)
    ends = ((x0, y0), (x1, y1))
    where = f"step {k} -> {k + 1}: ({x0:.4g}, {y0:.4g}) -> ({x1:.4g}, {y1:.4g})"
    sp = problem.lattice.spacing
    d = math.hypot(x1 - x0, y1 - y0)
    if d > 1.01 * sp:
        return RuleBreak(f"{where} is {d / sp:.3g} lattice spacings, not to a neighbouring node: breaks adjacency, "
                         "eq. (13)", "13", k, ends)
    fixed = problem.structure.fixed_wing
    if d < 0.01 * sp:
        return RuleBreak(f"{where} stays on its node: a fixed wing cannot hover, eq. (14)" if fixed else
                         f"{where} stays on its node, which these kinematics do not allow, eq. (14)", "14", k, ends)
    if fixed and prev is not None:
        a = math.degrees(math.atan2(y1 - y0, x1 - x0) - math.atan2(y0 - prev[1], x0 - prev[0]))
        a = (a + 180.0) % 360.0 - 180.0
        allowed = ", ".join(f"{60 * t:+d}" for t in sorted(turns))
        return RuleBreak(f"{where} turns {abs(a):.0f} degrees; a fixed wing turns by {allowed} degrees per step: "
                         "breaks the turn rule, eq. (14)", "14", k, ends)
    return RuleBreak(f"{where} breaks the kinematics, eq. (14)", "14", k, ends)


def walk_objective(problem, walk: Walk) -> float:
    """Sum of rewards of the elements the walk covers, from ``L`` (eq. 9 with eq. 10 tight)."""
    covered = np.zeros(problem.elements.num_elements, dtype=bool)
    for k, i in zip(walk.steps, model_path(problem, walk)):
        col = problem.elements.location[k - 1][:, i]
        covered[col.nonzero()[0]] = True
    return float(problem.elements.weights[covered].sum())
