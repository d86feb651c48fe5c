import json
import math

import numpy as np
import pytest

from uavsearch.errors import InputError
from uavsearch.scenario import (Drift, Platform, Scenario, Sensor, bayes_update, dense_instance, glimpse_map,
                                load_scenario, save_scenario, scattered_instance, scenario_to_dict)


def test_paper_sensor_trap_numbers():
    printed = Sensor.paper_printed()
    assert printed.fov_radius == pytest.approx(0.735 / math.log(2), rel=1e-12)  # 1.06, not 2.5
    assert printed.glimpse(printed.fov_radius) == pytest.approx(0.5)
    ours = Sensor.paper()
    assert ours.fov_radius == 2.5 and ours.eta == 0.5
    assert ours.W == pytest.approx(2.5 * math.log(2))
    assert ours.glimpse(2.5) == pytest.approx(0.5)
    assert ours.in_fov(np.array([2.49, 2.5, 2.51])).tolist() == [True, True, False]


def test_glimpse_is_one_at_the_platform_and_decreasing():
    s = Sensor.paper()
    g = s.glimpse(np.array([0.0, 1.0, 2.0, 5.0]))
    assert g[0] == 1.0 and np.all(np.diff(g) < 0)
    assert g[1] == pytest.approx(1 - math.exp(-s.W))


def test_drift_moves_east_and_loses_mass_at_the_edge():
    pc = np.array([[0.1, 0.2, 0.3]])
    assert Drift(1, 0).advance(pc, 1).tolist() == [[0.0, 0.1, 0.2]]
    assert Drift(1, 0).advance(pc, 3).sum() == 0
    assert Drift(-1, 0).advance(pc, 1).tolist() == [[0.2, 0.3, 0.0]]
    grid = np.arange(6.0).reshape(2, 3) / 100
    assert Drift(0, 1).advance(grid, 1).tolist() == [[0, 0, 0], [0.0, 0.01, 0.02]]


def test_bayes_update_matches_eqs_4_and_5_by_hand():
    pc = np.array([[0.2, 0.3, 0.5]])
    pg = np.array([[0.5, 0.0, 1.0]])
    # miss: 0.1, 0.3, 0.0 ; B = 1/0.4 ; drift east by one
    out = bayes_update(pc, pg, Drift(1, 0))
    assert out == pytest.approx(np.array([[0.0, 0.25, 0.75]]))
    raw = bayes_update(pc, pg, Drift(0, 0), normalise=False)
    assert raw.sum() == pytest.approx(1 - (0.2 * 0.5 + 0.5 * 1.0))  # P(not detected)


def test_glimpse_map_centre_cell():
    g = glimpse_map((3, 3), 1.0, (1.5, 1.5), Sensor.paper())
    assert g[1, 1] == 1.0 and g[0, 0] == pytest.approx(Sensor.paper().glimpse(math.sqrt(2)))


@pytest.mark.parametrize("prior, text", [
    ([[0.5, float("nan")]], "must be finite"),
    ([[0.5, -0.1]], "non-negative"),
    ([[0.7, 0.7]], "exceeds 1"),
    ([1.0], "2-D"),
])
def test_bad_prior_is_named(prior, text):
    with pytest.raises(InputError) as e:
        Scenario(prior=np.array(prior))
    assert e.value.field == "prior" and text in str(e.value)


def test_bad_sensor_and_platform_fields_are_named():
    with pytest.raises(InputError, match="sensor.eta"):
        Sensor(W=1.0, eta=1.5)
    with pytest.raises(InputError, match="platform.kind"):
        Platform(kind="balloon")
    with pytest.raises(InputError, match="platform.relocation_speed"):
        Platform(speed=4, relocation_speed=3)


def test_generators_are_seeded_and_follow_sect_5_1():
    a, b = dense_instance(7), dense_instance(7)
    assert np.array_equal(a.prior, b.prior) and not np.array_equal(a.prior, dense_instance(8).prior)
    assert a.shape == (100, 100) and a.prior.sum() == pytest.approx(1.0)
    ys, xs = np.mgrid[0:100, 0:100] + 0.5
    assert (a.prior * xs).sum() == pytest.approx(50, abs=0.1) and (a.prior * ys).sum() == pytest.approx(30, abs=0.1)
    vx = (a.prior * (xs - 50) ** 2).sum()
    assert 40 - 1 < vx < 75 + 1
    s = scattered_instance(4)
    assert s.shape == (28, 36) and 0.1 <= s.meta["xi"] <= 0.5
    positive = s.prior[s.prior > 0]
    assert np.allclose(positive, positive[0]) and positive.sum() == pytest.approx(1.0)
    assert s.platform.speed == 4 and math.isinf(s.platform.relocation_speed) and s.drift == Drift(1, 0)


def test_instance_file_round_trip(tmp_path):
    sc = scattered_instance(2)
    path = save_scenario(sc, tmp_path / "i.json")
    back = load_scenario(path)
    assert np.array_equal(back.prior, sc.prior) and back.sensor == sc.sensor and back.platform == sc.platform
    assert back.drift == sc.drift and back.name == sc.name


def _write(tmp_path, data):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    return p


@pytest.mark.parametrize("mutate, field", [
    (lambda d: d.pop("grid"), "grid"),
    (lambda d: d["grid"].update(nx="ten"), "grid.nx"),
    (lambda d: d["sensor"].update(eta="half"), "sensor.eta"),
    (lambda d: d["platform"].pop("kind"), "platform.kind"),
    (lambda d: d["drift"].update(dx=0.5), "drift.dx"),
    (lambda d: d.update(prior=[[1.0]]), "prior"),
    (lambda d: d.update(format="other"), "format"),
])
def test_instance_file_errors_name_the_field(tmp_path, mutate, field):
    data = scenario_to_dict(scattered_instance(0))
    mutate(data)
    with pytest.raises(InputError) as e:
        load_scenario(_write(tmp_path, data))
    assert e.value.field == field


def test_instance_file_with_nan_is_rejected(tmp_path):
    data = scenario_to_dict(scattered_instance(0))
    data["prior"][0][0] = float("nan")
    p = tmp_path / "nan.json"
    p.write_text(json.dumps(data))  # json writes NaN
    with pytest.raises(InputError, match="finite"):
        load_scenario(p)
