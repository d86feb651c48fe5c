"""The standing hostile-input suite (issue 21): property-based fuzzing of the API constructors and the file readers,
and the command-line campaign of ``tests/hostile_campaign.py``.

Property: whatever a caller passes, the package either accepts it (and what it built is sound) or refuses it with
an :class:`~uavsearch.errors.InputError` naming the field -- never another exception.  The quick run keeps a
slice (25 examples each and one CLI case in 120); the slow set runs a quarter of the
campaign; ``python tests/hostile_campaign.py OUT.jsonl`` runs all of it.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uavsearch.errors import InputError

import hostile_campaign

#: any value a hostile caller may pass where a number, a flag or a name is meant
HOSTILE = st.one_of(
    st.none(), st.booleans(), st.integers(-10**30, 10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.sampled_from([np.float32(5), np.int64(3), np.bool_(True), np.float64("nan"), 1 + 2j, [1, 2], {"a": 1},
                     b"4", "fixed-wing", "rotary-wing", "4", 1e-300, 1e300, -0.0]),
)
#: derandomized: the same examples on every run, so a CI run is reproducible; UAVSEARCH_FUZZ_RANDOM=1 hunts with
#: fresh random examples (and --hypothesis-seed=N) instead
QUICK = settings(max_examples=25, deadline=None, derandomize=not os.environ.get("UAVSEARCH_FUZZ_RANDOM"),
                 suppress_health_check=[HealthCheck.too_slow])


def _accepted_or_refused(make):
    """Call ``make``: it returns a value or raises InputError; anything else fails the test."""
    try:
        return make()
    except InputError as exc:
        assert exc.field and str(exc)
        return None


@QUICK
@given(kind=HOSTILE, speed=HOSTILE, reloc=HOSTILE)
def test_platform_is_valid_or_refused(kind, speed, reloc):
    from uavsearch.scenario import Platform

    p = _accepted_or_refused(lambda: Platform(kind=kind, speed=speed, relocation_speed=reloc))
    if p is not None:
        assert p.kind in ("fixed-wing", "rotary-wing") and math.isfinite(p.speed) and p.speed > 0
        assert p.relocation_speed > 0 and not isinstance(p.speed, bool)


@QUICK
@given(W=HOSTILE, eta=HOSTILE)
def test_sensor_is_valid_or_refused(W, eta):
    from uavsearch.scenario import Sensor

    s = _accepted_or_refused(lambda: Sensor(W, eta))
    if s is not None:
        assert math.isfinite(s.W) and s.W > 0 and 0 < s.eta <= 1 and math.isfinite(s.fov_radius)


@QUICK
@given(time_limit=HOSTILE, threads=HOSTILE, gap=HOSTILE, seed=HOSTILE)
def test_solve_options_are_valid_or_refused(time_limit, threads, gap, seed):
    from uavsearch.solvers import SolveOptions

    o = _accepted_or_refused(lambda: SolveOptions(time_limit=time_limit, threads=threads, rel_gap=gap, seed=seed))
    if o is not None:
        assert o.time_limit is None or (type(o.time_limit) is float and 0 < o.time_limit < math.inf)
        assert type(o.threads) is int and o.threads >= 1 and type(o.rel_gap) is float and 0 <= o.rel_gap < 1


@QUICK
@given(K=HOSTILE, tau=HOSTILE)
def test_build_problem_is_valid_or_refused(K, tau):
    from uavsearch.problem import build_problem
    from uavsearch.scenario import scattered_instance

    sc = scattered_instance(0, shape=(8, 10))
    p = _accepted_or_refused(lambda: build_problem(sc, K, tau=tau))
    if p is not None:
        assert 1 <= p.K <= 200 and p.n >= 0


@QUICK
@given(separation=HOSTILE, K=st.one_of(HOSTILE, st.integers(1, 3)), n=st.integers(0, 3))
def test_build_team_is_valid_or_refused(separation, K, n):
    from uavsearch.problem.team import build_team
    from uavsearch.scenario import Platform, scattered_instance

    sc = scattered_instance(0, shape=(8, 10))
    t = _accepted_or_refused(lambda: build_team(sc, [Platform()] * n, K, separation=separation))
    if t is not None:
        assert 1 <= len(t.members) <= 8 and t.separation in (True, False)


def _valid_instance() -> dict:
    from uavsearch.scenario import scattered_instance
    from uavsearch.scenario.io import scenario_to_dict

    return json.loads(json.dumps(scenario_to_dict(scattered_instance(0, shape=(6, 8)))))


def _paths(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(d, list) and d and not isinstance(d[0], (int, float)):
        for i, v in enumerate(d[:2]):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


JSONISH = st.recursive(st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20), st.floats(), st.text(max_size=8)),
                       lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
                       max_leaves=6)


@QUICK
@given(data=st.data())
def test_an_instance_file_with_one_field_changed_is_read_or_refused(tmp_path_factory, data):
    """One field of a valid instance file set to anything JSON can hold (or removed): read or refused."""
    from uavsearch.scenario import load_scenario

    d = _valid_instance()
    paths = list(_paths(d))
    where = data.draw(st.sampled_from(paths))
    node = d
    for k in where[:-1]:
        node = node[k]
    if data.draw(st.booleans()):
        node[where[-1]] = data.draw(JSONISH)
    elif isinstance(node, dict):
        del node[where[-1]]
    f = tmp_path_factory.mktemp("inst") / "i.json"
    f.write_text(json.dumps(d, allow_nan=True))
    sc = _accepted_or_refused(lambda: load_scenario(f))
    if sc is not None:
        assert np.isfinite(sc.prior).all() and (sc.prior >= 0).all() and sc.prior.ndim == 2


CSV_CELL = st.one_of(st.sampled_from(["0", "1", "2.5", "-1", "nan", "inf", "", "x", "1e308", "1e999"]),
                     st.text(max_size=4))


@QUICK
@given(header=st.lists(st.sampled_from(["particle", "time", "time_s", "x", "y", "lat", "lon", "weight", "other"]),
                       min_size=1, max_size=6, unique=True),
       rows=st.lists(st.lists(CSV_CELL, min_size=1, max_size=6), max_size=6))
def test_a_particle_csv_is_read_or_refused(tmp_path_factory, header, rows):
    from uavsearch.scenario.particles import read_particles

    f = tmp_path_factory.mktemp("pcl") / "p.csv"
    f.write_text("\n".join([",".join(header)] + [",".join(r) for r in rows]) + "\n", encoding="utf-8")
    cloud = _accepted_or_refused(lambda: read_particles(f))
    if cloud is not None:
        assert np.isfinite(cloud.x).all() and np.isfinite(cloud.y).all()


@QUICK
@given(team=JSONISH)
def test_a_team_file_is_read_or_refused(tmp_path_factory, team):
    from uavsearch.problem.team import read_team_file
    from uavsearch.scenario import Platform

    f = tmp_path_factory.mktemp("team") / "t.json"
    f.write_text(json.dumps({"aircraft": team} if not isinstance(team, dict) else team))
    _accepted_or_refused(lambda: read_team_file(f, Platform()))


# -- the command line -----------------------------------------------------------------------------------------

CASES = hostile_campaign.cases()


def _slice(step, offset=0):
    return [pytest.param(c, id=c.id) for c in CASES[offset::step]]


def _check(case):
    row = hostile_campaign.run_case(case, timeout=120)
    assert row["outcome"] in hostile_campaign.GOOD, row


@pytest.mark.parametrize("case", _slice(120))
def test_the_command_line_refuses_hostile_values_cleanly(case):
    _check(case)


@pytest.mark.slow
@pytest.mark.parametrize("case", _slice(4, 1))
def test_the_command_line_campaign(case):
    _check(case)


# -- the Python API (tests/api_campaign.py: every entry point, every parameter, 22 hostile values) --------------

import api_campaign  # noqa: E402

API_CASES = api_campaign.cases()


@pytest.fixture(scope="module")
def api_world():
    return api_campaign.World()


def _check_api(case, world):
    row = api_campaign.run_case(case, world, timeout=120)
    assert row["verdict"] not in api_campaign.DEFECTS, row


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id) for c in API_CASES[::40]])
def test_the_python_api_refuses_hostile_values_cleanly(case, api_world):
    _check_api(case, api_world)


@pytest.mark.slow
@pytest.mark.parametrize("case", [pytest.param(c, id=c.id) for c in API_CASES[1::3]])
def test_the_python_api_campaign(case, api_world):
    _check_api(case, api_world)
