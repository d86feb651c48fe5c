"""The hostile-input campaign of the Python API: every public constructor and entry point, every parameter, the
same 22 hostile values (issue 21's API table, counted the way ``hostile_campaign.py`` counts the command line).

Each case calls one function with one argument replaced; everything else is a valid small instance.  What a
value is for that parameter is declared once per parameter (:data:`KINDS`): legitimate (must be accepted),
invalid (must be refused with the package's :class:`~uavsearch.errors.UavsearchError`, naming the field) or
either (a value the package may take or refuse, such as 1e-300 for a speed).  A case runs in a forked child (the
package already imported) with a time limit and an address-space limit, and ends as one of:

* ``refused`` (a package error) or ``accepted`` -- right or wrong by the parameter's kind: an invalid value
  accepted is ``silently accepted``, a legitimate one refused is ``wrongly refused``;
* ``traceback`` (any other exception), ``memory`` (MemoryError or the limit), ``hang`` (the time limit).

``python tests/api_campaign.py OUT.jsonl [SRC]`` runs every case (against the package in SRC if given, for a
before/after count) and prints the table; ``tests/test_fuzz.py`` runs a slice of it.
"""

from __future__ import annotations

import json
import math
import os
import resource
import sys
import time
from dataclasses import dataclass

import numpy as np

#: the hostile values, by name (made in the child, so ``object()`` and the arrays are fresh)
VALUES = {
    "None": lambda: None, "True": lambda: True, "False": lambda: False, "'x'": lambda: "x", "''": lambda: "",
    "-1": lambda: -1, "0": lambda: 0, "0.5": lambda: 0.5, "3": lambda: 3, "1e300": lambda: 1e300,
    "1e-300": lambda: 1e-300, "nan": lambda: math.nan, "inf": lambda: math.inf, "-inf": lambda: -math.inf,
    "1+2j": lambda: 1 + 2j, "[1]": lambda: [1], "{}": lambda: {}, "object()": lambda: object(),
    "np.float32(5)": lambda: np.float32(5), "np.int64(3)": lambda: np.int64(3), "np.bool_(True)": lambda: np.bool_(True),
    "b'4'": lambda: b"4",
}
NUMBERS = {"-1": -1, "0": 0, "0.5": 0.5, "3": 3, "1e300": 1e300, "1e-300": 1e-300, "np.float32(5)": 5.0,
           "np.int64(3)": 3}
INTEGERS = {"-1": -1, "0": 0, "3": 3, "np.int64(3)": 3}
BOOLS = {"True", "False", "np.bool_(True)"}


# -- what each value is for a kind of parameter: "ok", "bad" or "any" -----------------------------------------

def number(lo=None, hi=None, lo_open=False, hi_open=False, tiny="any", optional=False, inf_ok=False, either=()):
    def judge(name):
        if name in either:
            return "any"
        if name == "None":
            return "ok" if optional else "bad"
        if name == "inf" and inf_ok:
            return "ok"
        if name not in NUMBERS:
            return "bad"
        v = NUMBERS[name]
        if (lo is not None and (v < lo or (lo_open and v == lo))) or (hi is not None and (v > hi or (hi_open and v == hi))):
            return "bad"
        if name == "1e-300":
            return tiny
        if name == "1e300":
            return "any" if hi is None else "bad"
        return "ok"
    return judge


def integer(lo=None, hi=None, optional=False, big="any"):
    def judge(name):
        if name == "None":
            return "ok" if optional else "bad"
        if name == "np.float32(5)":
            return "any"                             # a whole-valued float: taken or refused
        if name not in INTEGERS:
            return "bad"
        v = INTEGERS[name]
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            return "bad"
        return "ok"
    return judge


def boolean(name):
    return "ok" if name in BOOLS else "bad"


def text(choices=None, optional=False):
    def judge(name):
        if name == "None":
            return "ok" if optional else "bad"
        if name in ("'x'", "''"):
            value = {"'x'": "x", "''": ""}[name]
            return "ok" if choices is None or value in choices else "bad"
        return "bad"
    return judge


def anything_but(*ok):
    """An object parameter (a scenario, a problem, a platform ...): none of the hostile values is one, except
    those named (``"None"`` where the parameter is optional)."""
    return lambda name: "ok" if name in ok else "bad"


def either(name):
    return "any"


# -- the valid small instance every case starts from ----------------------------------------------------------

class World:
    def __init__(self):
        from uavsearch.problem import build_problem
        from uavsearch.scenario import scattered_instance

        self.sc = scattered_instance(3)
        self.problem = build_problem(self.sc, 3)
        self._spec = None

    @property
    def team(self):
        from uavsearch.problem.team import build_team
        from uavsearch.scenario import Platform

        return build_team(self.sc, [Platform(), Platform()], 3)

    @property
    def team_walks(self):
        from uavsearch.solvers.team import sequential

        return sequential(self.team).walks

    @property
    def spec(self):
        if self._spec is None:
            from uavsearch.models import build_spec

            self._spec = build_spec(self.problem, "flow")
        return self._spec


def _entries():
    """``(entry, parameter, kind, call)``: ``call(world, value)`` calls the entry with the parameter set."""
    from uavsearch.scenario import Drift, Platform, Scenario, Sensor, dense_instance, load_scenario
    from uavsearch.scenario.geo import GeoReference

    def prior(w):
        return w.sc.prior

    e = []

    def add(entry, param, kind, call):
        e.append((entry, param, kind, call))

    add("Platform", "kind", text(("fixed-wing", "rotary-wing")), lambda w, v: Platform(kind=v))
    add("Platform", "speed", number(0, lo_open=True), lambda w, v: Platform(speed=v))
    # the relocation speed must exceed the search speed (4, Sect. 3.2)
    add("Platform", "relocation_speed", number(4, lo_open=True, inf_ok=True), lambda w, v: Platform(relocation_speed=v))
    add("Sensor", "W", number(0, lo_open=True), lambda w, v: Sensor(W=v))
    add("Sensor", "eta", number(0, 1, lo_open=True, hi_open=True), lambda w, v: Sensor(W=1.7, eta=v))
    add("Sensor.from_fov_radius", "radius", number(0, lo_open=True), lambda w, v: Sensor.from_fov_radius(v))
    add("Drift", "dx", integer(), lambda w, v: Drift(dx=v))
    add("Drift", "dy", integer(), lambda w, v: Drift(dy=v))
    add("Scenario", "prior", anything_but(), lambda w, v: Scenario(prior=v))
    add("Scenario", "cell_size", number(0, lo_open=True), lambda w, v: Scenario(prior=prior(w), cell_size=v))
    add("Scenario", "drift", anything_but(), lambda w, v: Scenario(prior=prior(w), drift=v))
    add("Scenario", "sensor", anything_but(), lambda w, v: Scenario(prior=prior(w), sensor=v))
    add("Scenario", "platform", anything_but(), lambda w, v: Scenario(prior=prior(w), platform=v))
    add("Scenario", "name", text(), lambda w, v: Scenario(prior=prior(w), name=v))
    add("Scenario", "meta", anything_but("{}"), lambda w, v: Scenario(prior=prior(w), meta=v))
    add("Scenario", "geo", anything_but("None"), lambda w, v: Scenario(prior=prior(w), geo=v))
    add("GeoReference", "origin", anything_but(), lambda w, v: GeoReference(origin=v))
    add("GeoReference", "metres_per_unit", number(1e-6, 1e5, tiny="bad"),
        lambda w, v: GeoReference(origin=(54.0, 7.0), metres_per_unit=v))
    add("GeoReference", "step_seconds", number(1e-3, 86400, tiny="bad"),
        lambda w, v: GeoReference(origin=(54.0, 7.0), step_seconds=v))
    add("GeoReference", "altitude_m", number(0, 20000), lambda w, v: GeoReference(origin=(54.0, 7.0), altitude_m=v))
    add("GeoReference", "crs", anything_but(), lambda w, v: GeoReference(crs=v, origin_xy=(500000.0, 6e6)))
    add("GeoReference", "home", anything_but("None"), lambda w, v: GeoReference(origin=(54.0, 7.0), home=v))
    add("dense_instance", "seed", integer(0), lambda w, v: dense_instance(v))
    add("dense_instance", "shape", anything_but(), lambda w, v: dense_instance(0, shape=v))
    add("dense_instance", "platform", anything_but("None"), lambda w, v: dense_instance(0, platform=v))

    from uavsearch.problem import build_problem

    add("build_problem", "scenario", anything_but(), lambda w, v: build_problem(v, 3))
    add("build_problem", "K", integer(1, 200), lambda w, v: build_problem(w.sc, v))
    add("build_problem", "start", anything_but("None"), lambda w, v: build_problem(w.sc, 3, start=v))
    add("build_problem", "tau", number(0, 1, hi_open=True, either=("0.5",)), lambda w, v: build_problem(w.sc, 3, tau=v))
    add("build_problem", "dilated", boolean, lambda w, v: build_problem(w.sc, 3, dilated=v))
    # [1]: a rule of left turns only, a rule all the same
    add("build_problem", "turns", lambda v: "any" if v == "[1]" else "bad", lambda w, v: build_problem(w.sc, 3, turns=v))

    from uavsearch.problem.team import build_team, read_team_file

    add("build_team", "scenario", anything_but(), lambda w, v: build_team(v, [Platform(), Platform()], 3))
    add("build_team", "platforms", anything_but(), lambda w, v: build_team(w.sc, v, 3))
    add("build_team", "K", integer(1, 200), lambda w, v: build_team(w.sc, [Platform(), Platform()], v))
    add("build_team", "starts", anything_but("None"), lambda w, v: build_team(w.sc, [Platform(), Platform()], 3, v))
    add("build_team", "tau", number(0, 1, hi_open=True, either=("0.5",)),
        lambda w, v: build_team(w.sc, [Platform(), Platform()], 3, tau=v))
    add("build_team", "separation", boolean, lambda w, v: build_team(w.sc, [Platform(), Platform()], 3, separation=v))
    add("read_team_file", "path", anything_but(), lambda w, v: read_team_file(v, w.sc.platform))

    from uavsearch.native.team_lp import team_lp_bound
    from uavsearch.solvers.team import ascent

    add("team_lp_bound", "team", anything_but(), lambda w, v: team_lp_bound(v))
    add("team_lp_bound", "time_limit", number(0, lo_open=True, optional=True, hi=604800),
        lambda w, v: team_lp_bound(w.team, time_limit=v))
    add("team_lp_bound", "rel_tol", number(0, 1, hi_open=True), lambda w, v: team_lp_bound(w.team, rel_tol=v))
    add("team_lp_bound", "smoothing", number(0, 1, hi_open=True), lambda w, v: team_lp_bound(w.team, smoothing=v))
    add("team_lp_bound", "plan", anything_but("None"), lambda w, v: team_lp_bound(w.team, plan=v))
    add("team_lp_bound", "pricing_gap", number(0, 1, hi_open=True), lambda w, v: team_lp_bound(w.team, pricing_gap=v))
    add("team_lp_bound", "max_iterations", integer(1, 10**7), lambda w, v: team_lp_bound(w.team, max_iterations=v))
    from uavsearch.native.team_bp import team_bp_bound

    # a few nodes at most: a legitimate value runs the tree, and the campaign judges the refusal of the others
    add("team_bp_bound", "team", anything_but(), lambda w, v: team_bp_bound(v, max_nodes=3))
    add("team_bp_bound", "plan", anything_but("None"), lambda w, v: team_bp_bound(w.team, plan=v, max_nodes=3))
    add("team_bp_bound", "time_limit", number(0, lo_open=True, optional=True, hi=604800),
        lambda w, v: team_bp_bound(w.team, time_limit=v, max_nodes=3))
    add("team_bp_bound", "rel_tol", number(0, 1, hi_open=True), lambda w, v: team_bp_bound(w.team, rel_tol=v, max_nodes=3))
    add("team_bp_bound", "smoothing", number(0, 1, hi_open=True),
        lambda w, v: team_bp_bound(w.team, smoothing=v, max_nodes=3))
    add("team_bp_bound", "max_nodes", integer(1, 10**7), lambda w, v: team_bp_bound(w.team, max_nodes=v))
    add("team_bp_bound", "pricing_gap", number(0, 1, hi_open=True),
        lambda w, v: team_bp_bound(w.team, pricing_gap=v, max_nodes=3))
    add("team_bp_bound", "branching", text(("group", "member")),
        lambda w, v: team_bp_bound(w.team, branching=v, max_nodes=3))
    add("ascent", "team", anything_but(), lambda w, v: ascent(v, w.team_walks))
    add("ascent", "walks", anything_but(), lambda w, v: ascent(w.team, v))
    add("ascent", "time_limit", number(0, lo_open=True, optional=True, hi=604800),
        lambda w, v: ascent(w.team, w.team_walks, time_limit=v))
    add("ascent", "rounds", integer(1, 1000), lambda w, v: ascent(w.team, w.team_walks, rounds=v))
    add("ascent", "block", integer(1, 2), lambda w, v: ascent(w.team, w.team_walks, block=v))

    from uavsearch.solvers import SolveOptions, solve

    add("SolveOptions", "time_limit", number(0, lo_open=True, optional=True), lambda w, v: SolveOptions(time_limit=v))
    add("SolveOptions", "threads", integer(1, 1024), lambda w, v: SolveOptions(threads=v))
    add("SolveOptions", "rel_gap", number(0, 1), lambda w, v: SolveOptions(rel_gap=v))
    add("SolveOptions", "seed", integer(0), lambda w, v: SolveOptions(seed=v))
    add("SolveOptions", "verbose", boolean, lambda w, v: SolveOptions(verbose=v))
    add("SolveOptions", "solver_options", anything_but("{}"), lambda w, v: SolveOptions(solver_options=v))
    add("SolveOptions", "warm_start", anything_but("None"), lambda w, v: SolveOptions(warm_start=v))
    add("solve", "problem", anything_but(), lambda w, v: solve(v))
    add("solve", "solver", text(()), lambda w, v: solve(w.problem, v))
    add("solve", "formulation", text(()), lambda w, v: solve(w.problem, "highs", v))
    add("solve", "options", anything_but("None"), lambda w, v: solve(w.problem, options=v))
    add("solve", "check", text(("error", "warn")), lambda w, v: solve(w.problem, "highs", "flow", check=v))
    add("solve", "spent", number(0), lambda w, v: solve(w.problem, spent=v))

    from uavsearch.models import build_spec

    add("build_spec", "problem", anything_but(), lambda w, v: build_spec(v))
    add("build_spec", "formulation", text(()), lambda w, v: build_spec(w.problem, v))
    add("BILPSpec.without", "names", text(()), lambda w, v: w.spec.without(v))
    add("BILPSpec.show", "family", text(()), lambda w, v: w.spec.show(v))
    add("BILPSpec.show", "rows", lambda v: "ok" if v in ("3", "np.int64(3)", "0", "-1", "[1]") else "bad", lambda w, v: w.spec.show("coverage", v))
    add("BILPSpec.write", "path", anything_but(), lambda w, v: w.spec.write(v))
    add("BILPSpec.write", "fmt", text(("mps", "lp"), optional=True), lambda w, v: w.spec.write("m.mps", v))
    add("BILPSpec.scaled", "s", number(0, lo_open=True), lambda w, v: w.spec.scaled(v))

    from uavsearch.planning import make_planner, simulate

    def planner():
        return make_planner("greedy", K=3)

    add("simulate", "scenario", anything_but(), lambda w, v: simulate(v, planner(), 3))
    add("simulate", "planner", anything_but(), lambda w, v: simulate(w.sc, v, 3))
    add("simulate", "steps", integer(1, 10**5), lambda w, v: simulate(w.sc, planner(), v))
    add("simulate", "mode", text(("expected", "sampled")), lambda w, v: simulate(w.sc, planner(), 3, v))
    add("simulate", "seed", integer(0), lambda w, v: simulate(w.sc, planner(), 3, "sampled", seed=v))
    add("simulate", "keep_maps", boolean, lambda w, v: simulate(w.sc, planner(), 3, keep_maps=v))
    add("simulate", "sensor_range", number(0, lo_open=True, optional=True, inf_ok=True),   # inf: the bare sensor
        lambda w, v: simulate(w.sc, planner(), 3, sensor_range=v))
    add("simulate", "platforms", anything_but("None"), lambda w, v: simulate(w.sc, planner(), 3, platforms=v))
    add("make_planner", "name", text(()), lambda w, v: make_planner(v))
    add("make_planner", "K", integer(1, 200), lambda w, v: make_planner("bilp", K=v))
    add("make_planner", "solver", text(()), lambda w, v: make_planner("bilp", solver=v))
    add("make_planner", "seconds_per_step", number(0, lo_open=True), lambda w, v: make_planner("bilp", seconds_per_step=v))
    add("make_planner", "tau", number(0, 1, hi_open=True, either=("0.5",)), lambda w, v: make_planner("bilp", tau=v))
    add("make_planner", "launch", anything_but("None"), lambda w, v: make_planner("bilp", launch=v))
    add("make_planner", "aircraft", integer(1, 8), lambda w, v: make_planner("bilp", aircraft=v))
    add("make_planner", "separation", boolean, lambda w, v: make_planner("bilp", aircraft=2, separation=v))
    add("load_scenario", "path", anything_but(), lambda w, v: load_scenario(v))

    from uavsearch.scenario.particles import read_particles

    add("read_particles", "path", anything_but(), lambda w, v: read_particles(v))

    from uavsearch.bench.sweep import plan_table1

    add("plan_table1", "instances", anything_but(), lambda w, v: plan_table1(instances=v, seeds=range(1)))
    # seeds and Ks are lists (``seeds=range(20)``; the command line's ``--seeds N`` is a count)
    add("plan_table1", "seeds", anything_but("[1]"), lambda w, v: plan_table1(seeds=v))
    add("plan_table1", "Ks", anything_but("[1]"), lambda w, v: plan_table1(Ks=v, seeds=range(1)))
    add("plan_table1", "time_limit", number(0, lo_open=True, optional=True),
        lambda w, v: plan_table1(seeds=range(1), time_limit=v))
    add("plan_table1", "time_limit_per_step", number(0, lo_open=True),
        lambda w, v: plan_table1(seeds=range(1), time_limit_per_step=v))
    add("plan_table1", "platform", text(("fixed-wing", "rotary-wing")), lambda w, v: plan_table1(seeds=range(1), platform=v))
    return e


@dataclass(frozen=True)
class Case:
    id: str
    entry: str
    param: str
    value: str
    expect: str                 # "ok", "bad" or "any"


def cases() -> list[Case]:
    out = []
    for entry, param, kind, _ in _entries():
        for value in VALUES:
            out.append(Case(f"{entry}({param}={value})", entry, param, value, kind(value)))
    return out


def run_case(case: Case, world: World, timeout: float = 60.0, memory_gib: float = 4.0) -> dict:
    """Run one case in a forked child; classify how it ended and judge it against the parameter's kind."""
    import tempfile

    call = next(c for en, pa, _, c in _entries() if en == case.entry and pa == case.param)
    tmp = tempfile.mkdtemp(prefix="uavsearch-api-")
    r, wfd = os.pipe()
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        outcome, detail = "traceback", ""
        try:
            lim = int(memory_gib * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
            os.chdir(tmp)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            from uavsearch.errors import UavsearchError

            try:
                call(world, VALUES[case.value]())
                outcome = "accepted"
            except UavsearchError as exc:
                outcome, detail = "refused", str(exc).splitlines()[0][:300]
            except MemoryError:
                outcome = "memory"
            except BaseException as exc:  # noqa: BLE001 - a raw exception is the finding
                outcome, detail = "traceback", f"{type(exc).__name__}: {exc}"[:300]
        finally:
            os.write(wfd, json.dumps({"outcome": outcome, "detail": detail}).encode())
            os._exit(0)
    os.close(wfd)
    from hostile_campaign import wait_or_kill

    status = wait_or_kill(pid, t0 + timeout)
    if status is None:
        os.close(r)
        return _judge(case, "hang", f"still running after {timeout:g} s", time.perf_counter() - t0)
    data = os.read(r, 1 << 16)
    os.close(r)
    got = json.loads(data) if data else {"outcome": "memory" if status else "traceback", "detail": f"status {status}"}
    return _judge(case, got["outcome"], got["detail"], time.perf_counter() - t0)


def _judge(case: Case, outcome: str, detail: str, seconds: float) -> dict:
    verdict = outcome
    if outcome == "accepted" and case.expect == "bad":
        verdict = "silently accepted"
    elif outcome == "refused" and case.expect == "ok":
        verdict = "wrongly refused"
    return {"id": case.id, "entry": case.entry, "param": case.param, "value": case.value, "expect": case.expect,
            "outcome": outcome, "verdict": verdict, "detail": detail, "seconds": round(seconds, 3)}


DEFECTS = ("traceback", "silently accepted", "wrongly refused", "memory", "hang")


def table(rows: list[dict]) -> str:
    from collections import Counter

    c = Counter(r["verdict"] for r in rows)
    clean = sum(1 for r in rows if r["verdict"] == "refused")
    ok = sum(1 for r in rows if r["verdict"] == "accepted")
    head = "| inputs | entries | clean refusal | accepted | tracebacks | silently accepted | wrongly refused | memory | hangs |"
    row = (f"| {len(rows)} | {len({r['entry'] for r in rows})} | {clean} | {ok} | {c['traceback']} | "
           f"{c['silently accepted']} | {c['wrongly refused']} | {c['memory']} | {c['hang']} |")
    return "\n".join([head, "|" + "---:|" * 9, row])


def main(argv: list[str]) -> int:
    out = argv[0]
    if len(argv) > 1:
        sys.path.insert(0, argv[1])
    world = World()
    rows = []
    all_cases = cases()
    with open(out, "w", encoding="utf-8") as fh:
        for n, case in enumerate(all_cases, 1):
            row = run_case(case, world)
            rows.append(row)
            fh.write(json.dumps(row) + "\n")
            if row["verdict"] in DEFECTS:
                print(f"[{n}/{len(all_cases)}] {row['verdict']}: {case.id}: {row['detail'][:160]}", file=sys.stderr)
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
