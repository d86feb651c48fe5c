"""Exhaustive enumeration of every feasible walk: the oracle of the conformance suite.

Independent of the BILP on purpose: walks are generated from the lattice's
axial coordinates and headings (not from ``A``, the line graph or the spec),
and each walk is scored by recomputing, from the scenario alone, which initial
cells it sees: at step ``k`` a waypoint at ``(x, y)`` sees the cells whose
centres lie within the FOV radius, and the target mass there started
``time_offset + k`` drift steps earlier (with a particle cloud: the particles within the FOV radius
at that step).  The shared inputs are the problem's
definition only: its node set ``V``, the reachability ``R`` and the start.

The number of walks grows as ``|V| 3^K`` (fixed wing) or ``|V| 7^K``
(rotary wing); :func:`count_walks` tells before you run it.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import InputError
from ..graphs.lattice import DIRECTIONS
from ..problem.kinematics import latest_start, next_headings
from ..problem.walk import make_walk
from .base import NativeBackend, register
from .result import SolveOptions, SolveResult, Status

#: Refuse instances with more walks than this (the oracle is for small cases).
MAX_WALKS = 3_000_000


def _moves_axial(fixed_wing: bool, turns: tuple[int, ...], heading: int | None) -> list[int | None]:
    """Headings of the next step (the turn rule of :func:`next_headings`); ``None`` is a hover."""
    if not fixed_wing:
        return [0, 1, 2, 3, 4, 5, None]
    return list(next_headings(heading, turns))


class _Geometry:
    """Coverage of a waypoint recomputed from the scenario (cached per lattice node and step)."""

    def __init__(self, problem) -> None:
        sc = problem.scenario
        self.sc = sc
        self.ny, self.nx = sc.shape
        self.r = sc.sensor.fov_radius
        self.cs = sc.cell_size
        self.offset = problem.time_offset
        self.lat = problem.lattice
        self.cache: dict[tuple[int, int], np.ndarray] = {}

    def seen(self, node: int, k: int) -> np.ndarray:
        key = (node, k)
        if key not in self.cache and self.sc.particles is not None:
            # a particle cloud: the particles inside the area within the FOV radius of the waypoint
            cloud = self.sc.particles
            px, py = cloud.at(self.offset + k)
            x, y = float(self.lat.x[node]), float(self.lat.y[node])
            w, h = self.sc.extent
            with np.errstate(invalid="ignore"):
                ok = (px >= 0) & (px < w) & (py >= 0) & (py < h) & self.sc.sensor.in_fov(np.hypot(px - x, py - y))
            self.cache[key] = np.flatnonzero(ok)
        if key not in self.cache:
            x, y = float(self.lat.x[node]), float(self.lat.y[node])
            ix = np.arange(max(0, int((x - self.r) / self.cs) - 1), min(self.nx, int((x + self.r) / self.cs) + 2))
            iy = np.arange(max(0, int((y - self.r) / self.cs) - 1), min(self.ny, int((y + self.r) / self.cs) + 2))
            gx, gy = np.meshgrid(ix, iy)
            d = np.hypot((gx + 0.5) * self.cs - x, (gy + 0.5) * self.cs - y)
            inside = self.sc.sensor.in_fov(d)
            steps = self.offset + k
            sx, sy = gx[inside] - steps * self.sc.drift.dx, gy[inside] - steps * self.sc.drift.dy
            ok = (sx >= 0) & (sx < self.nx) & (sy >= 0) & (sy < self.ny)
            self.cache[key] = (sy[ok] * self.nx + sx[ok]).astype(np.int64)
        return self.cache[key]

    def value(self, walk: list[tuple[int, int]]) -> float:
        found = np.unique(np.concatenate([self.seen(v, k) for k, v in walk]))
        if self.sc.particles is not None:
            return float(self.sc.particles.weight[found].sum())
        return float(self.sc.prior.ravel()[found].sum())


def _enumerate(problem):
    """Yield every feasible walk as ``[(k, lattice_id), ...]`` (under the problem's turn rule)."""
    turns = problem.turns
    lat = problem.lattice
    member = {(int(lat.q[v]), int(lat.r[v])): int(v) for v in problem.nodes}
    pos = {int(v): i for i, v in enumerate(problem.nodes)}
    reach = problem.reach
    K = problem.K
    fixed = problem.fixed_wing

    def reachable(v: int, k: int) -> bool:
        return bool(reach[k - 1, pos[v]])

    def extend(walk: list[tuple[int, int]], heading: int | None):
        k, v = walk[-1]
        if k == K:
            yield walk
            return
        for h in _moves_axial(fixed, turns, heading):
            if h is None:
                w = v
            else:
                w = member.get((int(lat.q[v]) + int(DIRECTIONS[h][0]), int(lat.r[v]) + int(DIRECTIONS[h][1])))
            if w is None or not reachable(w, k + 1):
                continue
            walk.append((k + 1, w))
            yield from extend(walk, h if h is not None else heading)
            walk.pop()

    if problem.start_nodes is not None:
        v0 = int(problem.nodes[problem.start_nodes[1]])
        heading = problem.structure.start[1] if fixed else None
        for walk in extend([(0, v0)], heading):
            yield walk[1:]
        return
    for k0 in range(1, latest_start(K) + 1):
        for v in problem.nodes:
            if reachable(int(v), k0):
                yield from extend([(k0, int(v))], None)


def count_walks(problem, limit: int | None = None) -> int:
    """The number of feasible walks (counts up to ``limit`` then stops)."""
    n = 0
    for _ in _enumerate(problem):
        n += 1
        if limit is not None and n > limit:
            break
    return n


def walk_count_bound(problem) -> float:
    """An upper bound on the number of walks: start options x branching^(K-1), before any enumeration."""
    branching = len({t % 6 for t in problem.turns}) if problem.fixed_wing else 7
    starts = problem.n * (1 if problem.start_nodes is not None else max(1, problem.K - 1))
    first = 6 if problem.fixed_wing and problem.start_nodes is None else branching
    return float(starts) * first * float(branching) ** max(problem.K - 2, 0)


def enumerate_optimum(problem, max_walks: int = MAX_WALKS):
    """``(best value, best walk, number of walks)`` by brute force over all feasible walks."""
    if walk_count_bound(problem) > 5 * max_walks:
        raise InputError("K", problem.K, f"enumeration would visit up to {walk_count_bound(problem):.3g} walks "
                         f"(limit {max_walks}); use bnb or a MILP backend, or a smaller instance")
    geo = _Geometry(problem)
    best, best_walk, count = -math.inf, None, 0
    for walk in _enumerate(problem):
        count += 1
        if count > max_walks:
            raise InputError("K", problem.K, f"enumeration would visit more than {max_walks} walks; use bnb, a MILP "
                             "backend or a smaller instance")
        val = geo.value(walk)
        if val > best + 1e-15:
            best, best_walk = val, list(walk)
    return best, best_walk, count


@register
class EnumerationBackend(NativeBackend):
    name = "enumerate"
    package = "uavsearch"
    module = "numpy"
    teams = True

    def solve_team(self, team, options: SolveOptions, formulation: str | None = None) -> SolveResult:
        """Every combination of the members' walks (the team oracle); a team of one is enumerated as one aircraft."""
        if len(team.members) == 1:
            return self.solve_problem(team.members[0], options, formulation)
        from .team import enumerate_team

        return enumerate_team(team)

    @classmethod
    def version(cls) -> str:
        from .. import __version__

        return f"uavsearch {__version__}"
    supports = frozenset()
    description = "brute force over all feasible walks (the oracle; small instances only)"

    def solve_problem(self, problem, options: SolveOptions, formulation: str | None = None) -> SolveResult:
        t0 = time.perf_counter()
        best, walk, count = enumerate_optimum(problem)
        t1 = time.perf_counter()
        pos = {int(v): i for i, v in enumerate(problem.nodes)}
        w = make_walk(problem, [k for k, _ in walk], [pos[v] for _, v in walk])
        return SolveResult(
            solver=self.name, formulation=None, status=Status.OPTIMAL, objective=best, bound=best,
            build_seconds=0.0, solve_seconds=t1 - t0, nodes=count, walk=w, size=None,
            solver_version=self.version(), message=f"{count} walks enumerated",
        )
