"""A team of aircraft planning one K-step stage together over the same map.

Each member is a platform (fixed or rotary wing, its own speed and sensor lattice) with its own start;
each gets its own :class:`~uavsearch.problem.SearchProblem` (reduced graph, reachability, walk
structure) built on the same scenario.  The members' elements are mapped onto one shared element set
(the union, keyed by the element's source: its initial cell, or its particle), so an element counts
once however many aircraft see it: the objective stays max coverage.

Separation (on by default): no two members on one lattice node at one step.  It is defined when the
members fly the same lattice (the same spacing); members on different lattices cannot share a node.

>>> from uavsearch.scenario import scattered_instance, Platform
>>> team = build_team(scattered_instance(3), [Platform(), Platform()], K=3)
>>> len(team.members), team.num_elements > 0, team.separation
(2, True, True)
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import validate
from ..errors import InputError
from .elements import Elements
from .kinematics import WalkStructure
from .problem import DEFAULT_TAU, SearchProblem, build_problem
from .start import FreeStart, Start
from .walk import Walk, check_walk, make_walk, model_path

#: a team of more than this many aircraft is refused (the joint model grows linearly, the enumeration
#: exponentially; real searches fly a handful)
MAX_TEAM = 8


@dataclass(frozen=True, eq=False)
class TeamProblem:
    members: tuple[SearchProblem, ...]
    sources: np.ndarray            # (E,) the shared elements' sources (initial cell or particle)
    weights: np.ndarray            # (E,) w_e
    member_elements: tuple[np.ndarray, ...]   # per member: its element i -> shared element index
    separation: bool

    @property
    def K(self) -> int:
        return self.members[0].K

    @property
    def num_elements(self) -> int:
        return int(self.weights.size)

    @property
    def scenario(self):
        return self.members[0].scenario

    @property
    def turns(self) -> tuple[int, ...]:
        """The members' turn rule (one rule for the team)."""
        return self.members[0].turns

    def with_turns(self, turns: tuple[int, ...]) -> TeamProblem:
        """The same team under the turn rule ``turns`` (``self`` when unchanged)."""
        if all(tuple(turns) == m.turns for m in self.members):
            return self
        return replace(self, members=tuple(m.with_turns(turns) for m in self.members))

    @property
    def same_lattice(self) -> bool:
        sp = {m.lattice.spacing for m in self.members}
        return len(sp) == 1

    def covered(self, walks: list[Walk]) -> np.ndarray:
        """Shared elements some member's walk sees (eq. 10 over the team); a member whose walk is ``None`` flies
        nothing."""
        out = np.zeros(self.num_elements, dtype=bool)
        for m, idx, walk in zip(self.members, self.member_elements, walks):
            if walk is None:
                continue
            for k, i in zip(walk.steps, model_path(m, walk)):
                out[idx[m.elements.location[k - 1][:, i].nonzero()[0]]] = True
        return out

    def paths(self, walks: list[Walk]) -> list[list[tuple[int, int]]]:
        """The walks as the native searches hold them: per member, ``(step, model index)`` of each waypoint."""
        return [list(zip(w.steps, model_path(m, w))) for m, w in zip(self.members, walks)]

    def walks_of(self, paths) -> list[Walk]:
        """The inverse of :meth:`paths`: a native search's ``(step, model index)`` per member as walks (step-0 start
        states left out)."""
        return [make_walk(m, [k for k, _ in p if k > 0], [v for k, v in p if k > 0])
                for m, p in zip(self.members, paths)]

    def objective(self, walks: list[Walk]) -> float:
        return float(self.weights[self.covered(walks)].sum())

    def check(self, walks: list[Walk]) -> list[str]:
        """Every rule the team's walks break: each member's kinematics, and separation."""
        if len(walks) != len(self.members):
            return [f"{len(walks)} walks for {len(self.members)} aircraft"]
        errs = []
        for j, (m, w) in enumerate(zip(self.members, walks)):
            errs += [f"aircraft {j + 1}: {e}" for e in check_walk(m, w)]
        if self.separation and self.same_lattice:
            seen: dict = {}
            for j, w in enumerate(walks):
                for wp in w.waypoints:
                    other = seen.setdefault((wp.k, wp.node), j)
                    if other != j:
                        errs.append(f"aircraft {other + 1} and {j + 1} both at node {wp.node} at step {wp.k} (separation)")
        return errs

    def describe(self) -> dict:
        return {"aircraft": len(self.members), "K": self.K, "elements": self.num_elements,
                "separation": self.separation and self.same_lattice,
                "members": [{"platform": m.scenario.platform.kind, "speed": m.scenario.platform.speed,
                             "start": m.start.describe(), "nodes": int(m.n)} for m in self.members]}


def build_team(scenario, platforms, K: int, starts: list[Start] | None = None, tau: float = DEFAULT_TAU,
               dilated: bool = True, separation: bool = True) -> TeamProblem:
    """The team's problem: one member problem per platform (with its start), elements shared."""
    from ..scenario import Platform, Scenario

    validate.instance("scenario", scenario, Scenario, "a Scenario")
    separation = validate.boolean("team.separation", separation)
    dilated = validate.boolean("dilated", dilated)
    platforms = validate.sequence("team.platforms", platforms,
                                  lambda f, v: validate.instance(f, v, Platform, "a Platform"), min_len=0)
    if not 1 <= len(platforms) <= MAX_TEAM:
        raise InputError("team", len(platforms), f"a team has 1 to {MAX_TEAM} aircraft")
    starts = [FreeStart()] * len(platforms) if starts is None else validate.sequence("team.starts", starts, min_len=0)
    if len(starts) != len(platforms):
        raise InputError("team.starts", len(starts), f"needs one start per aircraft ({len(platforms)})")
    if scenario.particles is not None and scenario.particles.group:
        # members group particles differently; the team keeps one element per particle and merges later
        from ..scenario.particles import ParticleCloud

        c = scenario.particles
        scenario = scenario.replace(particles=ParticleCloud(c.x, c.y, c.weight, group=False))
    members = [build_problem(scenario.replace(platform=p), K, s, tau, dilated) for p, s in zip(platforms, starts)]
    return team_of(members, separation)


def team_of(members, separation: bool = True) -> TeamProblem:
    """The team of the member problems ``members`` (one scenario, one K), their elements shared by source.  A
    single problem is a team of one, with its own elements (``team_of([problem])``)."""
    members = tuple(members)
    if len(members) == 1:
        m = members[0]
        return TeamProblem(members, m.elements.cells, m.elements.weights, (np.arange(m.elements.num_elements),),
                           bool(separation))
    src = np.unique(np.concatenate([m.elements.cells for m in members]))
    maps = tuple(np.searchsorted(src, m.elements.cells) for m in members)
    weights = np.zeros(src.size)
    for m, idx in zip(members, maps):
        weights[idx] = m.elements.weights
    return TeamProblem(members, src, weights, maps, bool(separation))


def residual(member: SearchProblem, covered_sources: np.ndarray, taken: list[tuple[int, int]] = ()) -> SearchProblem:
    """The member's problem on the residual map: elements already covered (by their sources) weigh 0, and the
    (step, lattice node) pairs in ``taken`` are out of reach (separation)."""
    w = np.where(np.isin(member.elements.cells, covered_sources), 0.0, member.elements.weights)
    elements = Elements(cells=member.elements.cells, weights=w, location=member.elements.location)
    reach = member.reach.copy()
    for k, node in taken:
        hit = np.flatnonzero(member.nodes == node)
        if hit.size:
            reach[k - 1, hit[0]] = False
    S = member.structure
    structure = WalkStructure(S.neighbours, reach, S.fixed_wing, S.start, S.turns)
    if not structure.has_walk:
        raise InputError("team", "separation", "a member has no walk left that keeps clear of the others")
    return replace(member, elements=elements, reach=reach, structure=structure)


# -- a team described in a file or in specs ---------------------------------------------------------------------

#: the fields of one aircraft in a team file
AIRCRAFT_FIELDS = ("kind", "speed", "relocation_speed", "start")


def read_team_file(path, default) -> tuple[list, list[Start], bool]:
    """``(platforms, starts, separation)`` of a team file: ``{"aircraft": [{"kind": "fixed-wing", "speed": 4,
    "relocation_speed": 8, "start": "free"}, ...], "separation": true}``; a field left out is ``default``'s (the
    instance's platform), a start is :func:`~uavsearch.problem.parse_start`'s text.  Every bad value is refused
    naming its place, e.g. ``team.aircraft[1].kind``."""
    import json

    from ..scenario import Platform
    from .start import parse_start

    p = validate.input_file("team", path, "team file (JSON)", 16 << 20)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError("team", str(path), f"cannot be read ({exc.strerror or exc})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError("team", str(path), f"is not a JSON file ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("aircraft"), list) or not data["aircraft"]:
        raise InputError("team", str(path), 'must be {"aircraft": [{...}, ...]}')
    if len(data["aircraft"]) > MAX_TEAM:
        raise InputError("team.aircraft", len(data["aircraft"]), f"a team has 1 to {MAX_TEAM} aircraft")
    platforms, starts = [], []
    for i, a in enumerate(data["aircraft"]):
        if not isinstance(a, dict):
            raise InputError(f"team.aircraft[{i}]", a, "must be an object")
        extra = sorted(set(a) - set(AIRCRAFT_FIELDS))
        if extra:
            raise InputError(f"team.aircraft[{i}].{extra[0]}", a[extra[0]], "is not an aircraft field")
        try:
            platforms.append(Platform(kind=a.get("kind", default.kind), speed=a.get("speed", default.speed),
                                      relocation_speed=validate.number("relocation_speed", a.get(
                                          "relocation_speed", default.relocation_speed), finite=False)))
        except InputError as exc:
            raise InputError(f"team.aircraft[{i}].{exc.field.split('.')[-1]}", exc.value, exc.problem) from None
        starts.append(parse_start(str(a.get("start", "free"))))
    sep = data.get("separation", True)
    if not isinstance(sep, bool):
        raise InputError("team.separation", sep, "must be true or false")
    return platforms, starts, sep


def team_from_specs(specs: list[str], default) -> tuple[list, list[Start]]:
    """``(platforms, starts)`` of ``KIND[:SPEED[:START]]`` specs (the command line's repeated ``--platform``); the
    relocation speed is ``default``'s."""
    from ..scenario import Platform
    from .start import parse_start

    if len(specs) > MAX_TEAM:
        raise InputError("platform", len(specs), f"a team has 1 to {MAX_TEAM} aircraft")
    platforms, starts = [], []
    for i, spec in enumerate(specs):
        parts = spec.split(":")
        if len(parts) > 3 or not parts[0]:
            raise InputError(f"platform[{i}]", spec, "must be KIND[:SPEED[:START]], e.g. fixed-wing:4:30,10,60")
        try:
            speed = float(parts[1]) if len(parts) > 1 and parts[1] else default.speed
        except ValueError:
            raise InputError(f"platform[{i}].speed", parts[1], "must be a number") from None
        try:
            platforms.append(Platform(kind=parts[0], speed=speed, relocation_speed=default.relocation_speed))
        except InputError as exc:
            raise InputError(f"platform[{i}].{exc.field.split('.')[-1]}", exc.value, exc.problem) from None
        starts.append(parse_start(parts[2]) if len(parts) > 2 else parse_start("free"))
    return platforms, starts


def team_from_options(scenario, team_file=None, aircraft: int | None = None, platforms=None,
                      separation: bool = True):
    """``(platforms, starts, separation)`` of a team given one way: a team file, ``aircraft`` copies of the
    scenario's platform (free starts), or ``KIND[:SPEED[:START]]`` specs, one per aircraft; ``separation``
    False turns it off whatever the file says."""
    given = [(o, v) for o, v in (("team", team_file), ("aircraft", aircraft), ("platform", platforms))
             if v is not None]
    if len(given) > 1:
        raise InputError(given[1][0], given[1][1], f"give a team one way: --{given[0][0]} or --{given[1][0]}, not both")
    if platforms:
        return (*team_from_specs(platforms, scenario.platform), separation)
    if aircraft is not None:
        return [scenario.platform] * aircraft, None, separation
    members, starts, sep = read_team_file(team_file, scenario.platform)
    return members, starts, sep and separation

