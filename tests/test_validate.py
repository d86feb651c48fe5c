"""uavsearch.validate: one check per kind of value, shared by the constructors, the readers and the CLI."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavsearch import validate
from uavsearch.errors import InputError
from uavsearch.problem import build_problem
from uavsearch.problem.team import build_team
from uavsearch.scenario import Platform, Scenario, Sensor, scattered_instance
from uavsearch.solvers import SolveOptions


@pytest.mark.parametrize("value", [5, 5.0, np.float32(5), np.int64(5), np.float64(5)])
def test_numpy_and_python_numbers_are_numbers(value):
    assert validate.number("x", value, 0, 10) == 5.0
    assert type(validate.number("x", value)) is float
    assert SolveOptions(time_limit=value).time_limit == 5.0


@pytest.mark.parametrize("value", [True, np.bool_(True), "5", None, 1j, float("nan"), float("inf"), [5]])
def test_what_is_not_a_finite_number_is_refused_naming_the_field(value):
    with pytest.raises(InputError, match=r"^time_limit="):
        SolveOptions(time_limit=value) if value is not None else validate.number("time_limit", value)


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_number_either_returns_a_value_in_range_or_raises(x):
    try:
        y = validate.number("x", x, -1.0, 1.0)
    except InputError as e:
        assert str(e).startswith("x=")
        assert not (-1.0 <= x <= 1.0) or math.isnan(x)
    else:
        assert -1.0 <= y <= 1.0


@pytest.mark.parametrize("value", [True, 2.0, "2", np.float64(2)])
def test_integers_are_integers(value):
    with pytest.raises(InputError, match="threads"):
        SolveOptions(threads=value)
    assert SolveOptions(threads=np.int32(2)).threads == 2


@pytest.mark.parametrize("make, field", [
    (lambda: Sensor(W=True), "sensor.W"),
    (lambda: Sensor.from_fov_radius(1e300), "sensor.fov_radius"),
    (lambda: Platform(speed=1e-9), "platform.speed"),
    (lambda: Platform(relocation_speed="fast"), "platform.relocation_speed"),
    (lambda: Platform(kind="jet"), "platform.kind"),
    (lambda: SolveOptions(verbose=1), "verbose"),
    (lambda: Scenario(prior=np.ones((4, 4)) / 16, platform="fixed-wing"), "platform"),
    (lambda: Scenario(prior=np.ones((4, 4)) / 16, cell_size=1e-300), "cell_size"),
    (lambda: build_team(scattered_instance(0), [Platform()], 3, separation="yes"), "team.separation"),
])
def test_constructors_refuse_bad_values_with_the_field(make, field):
    with pytest.raises(InputError) as e:
        make()
    assert str(e.value).startswith(field + "=")


def test_options_names_the_unknown_key_and_the_known_ones():
    schema = {"a": lambda f, v: validate.from_text(validate.integer, v, f, 0, 3)}
    assert validate.options("solver_option", {"a": "2"}, schema) == {"a": 2}
    with pytest.raises(InputError, match=r"solver_option\.b=1: unknown option; known: a"):
        validate.options("solver_option", {"b": 1}, schema)
    with pytest.raises(InputError, match=r"solver_option\.a=7"):
        validate.options("solver_option", {"a": 7}, schema)


def test_a_valid_scenario_still_builds():
    assert build_problem(scattered_instance(0), 3).K == 3
