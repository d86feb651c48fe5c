"""Search and rescue in the field: georeferencing (pyproj) and mission files that round-trip."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("pyproj")

from uavsearch.cli import main
from uavsearch.errors import InputError
from uavsearch.field.missionfile import (mission_waypoints, read_mission, walk_waypoints, write_mission)
from uavsearch.problem import build_problem
from uavsearch.scenario import load_scenario, save_scenario, scattered_instance
from uavsearch.scenario.geo import KNOT, GeoReference, geo_from_dict
from uavsearch.solvers import solve

# south-east (Sydney) and north-west (off Ireland): a swapped lat/lon cannot round-trip in either
ORIGINS = [(-33.95, 151.35), (54.2, -10.4)]


def _scenario(origin, cell_m=50.0):
    sc = scattered_instance(3)
    return sc.replace(geo=GeoReference(origin=origin, metres_per_unit=cell_m / sc.cell_size, altitude_m=120.0))


@pytest.mark.parametrize("origin", ORIGINS)
@pytest.mark.parametrize("fmt,suffix", [("plan", ".plan"), ("wpl", ".waypoints"), ("geojson", ".geojson"), ("kml", ".kml")])
def test_every_waypoint_round_trips_within_a_decimetre(tmp_path, origin, fmt, suffix):
    sc = _scenario(origin)
    p = build_problem(sc, 8)
    walk = solve(p, "bnb").walk
    wps = walk_waypoints(walk, sc)
    path = write_mission(tmp_path / f"m{suffix}", wps, sc)
    back = read_mission(path)
    assert len(back) == len(walk)
    g = sc.geo
    for w, (lat, lon, alt) in zip(walk.waypoints, back):
        assert abs(lat - origin[0]) < 0.5 and abs(lon - origin[1]) < 0.5          # lat/lon not swapped
        x, y = g.from_lonlat(lon, lat)
        err_m = math.hypot(x - w.x, y - w.y) * g.metres_per_unit
        assert err_m < 0.1, (fmt, err_m)
        assert alt == pytest.approx(120.0)


def test_plan_file_is_what_qgroundcontrol_expects(tmp_path):
    sc = _scenario(ORIGINS[0])
    walk = solve(build_problem(sc, 6), "bnb").walk
    plan = json.loads(write_mission(tmp_path / "m.plan", walk_waypoints(walk, sc), sc).read_text())
    assert plan["fileType"] == "Plan" and plan["version"] == 1
    m = plan["mission"]
    assert m["plannedHomePosition"][:2] == [ORIGINS[0][0], ORIGINS[0][1]]
    assert m["cruiseSpeed"] == pytest.approx(sc.geo.speed_mps(sc.platform.speed))
    nav = [it for it in m["items"] if it["command"] == 16]
    assert len(nav) == len(walk) and all(it["frame"] == 3 and it["type"] == "SimpleItem" for it in nav)
    assert [it["doJumpId"] for it in m["items"]] == list(range(1, len(m["items"]) + 1))
    assert m["items"][0]["command"] == 178                     # the cruise speed, set first


def test_wpl_columns(tmp_path):
    sc = _scenario(ORIGINS[1])
    walk = solve(build_problem(sc, 5), "bnb").walk
    lines = write_mission(tmp_path / "m.waypoints", walk_waypoints(walk, sc), sc).read_text().splitlines()
    assert lines[0] == "QGC WPL 110"
    rows = [ln.split("\t") for ln in lines[1:]]
    assert all(len(r) == 12 for r in rows)
    assert rows[0][:4] == ["0", "1", "0", "16"]                # home, current, absolute frame
    assert all(r[2] == "3" and r[3] == "16" for r in rows[1:])   # relative altitude, NAV_WAYPOINT


def test_bearings_are_true_north_clockwise_and_utm_convergence_is_counted():
    g = GeoReference(origin=(54.0, 7.5), metres_per_unit=100.0)
    assert g.bearing((0, 0), (10, 0)) == pytest.approx(90.0, abs=0.01)            # east
    assert g.bearing((0, 0), (0, -10)) == pytest.approx(180.0, abs=0.01)          # south
    import pyproj

    utm = GeoReference(crs="EPSG:32632", origin_xy=(700_000.0, 6_000_000.0), metres_per_unit=1.0)
    lon, lat = utm.to_lonlat(0.0, 0.0)
    conv = pyproj.Proj("EPSG:32632").get_factors(float(lon), float(lat)).meridian_convergence
    # east of the zone's central meridian grid north lies east of true north: a step to grid north has the
    # true bearing of the convergence
    assert conv > 1.0
    assert utm.bearing((0, 0), (0, 100)) == pytest.approx(conv, abs=0.01)


def test_speed_units_and_step_duration():
    g = geo_from_dict({"origin": {"lat": 10, "lon": 20}, "cell_size_m": 25, "speed_kn": 40}, 1.0, 4.0)
    assert g.step_seconds == pytest.approx(4 * 25 / (40 * KNOT))
    assert g.speed_mps(4.0) == pytest.approx(40 * KNOT)
    with pytest.raises(InputError, match="geo.step_seconds"):
        geo_from_dict({"origin": {"lat": 10, "lon": 20}, "cell_size_m": 25, "speed_mps": 10, "step_seconds": 3}, 1.0, 4.0)


@pytest.mark.parametrize("geo,field", [
    ({"origin": {"lat": 95, "lon": 7}, "cell_size_m": 50}, "geo.origin.lat"),
    ({"origin": {"lat": 54, "lon": 181}, "cell_size_m": 50}, "geo.origin.lon"),
    ({"origin": {"lat": 54, "lon": 7}}, "geo.cell_size_m"),
    ({"origin": {"lat": 54, "lon": 7}, "cell_size_m": -3}, "geo.cell_size_m"),
    ({"origin": {"lat": 54, "lon": 7}, "cell_size_m": 50, "altitude_m": "high"}, "geo.altitude_m"),
    ({"crs": "EPSG:4326", "origin_xy": {"x": 0, "y": 0}, "cell_size_m": 50}, "geo.crs"),
    ({"crs": "nonsense", "origin_xy": {"x": 0, "y": 0}, "cell_size_m": 50}, "geo.crs"),
    ({"cell_size_m": 50}, "geo"),
    ({"origin": {"lat": 54, "lon": 7}, "cell_size_m": 50, "colour": 1}, "geo.colour"),
])
def test_bad_geo_fields_are_exit_2_naming_the_field(tmp_path, capsys, geo, field):
    sc = scattered_instance(0)
    path = save_scenario(sc, tmp_path / "i.json")
    data = json.loads(path.read_text())
    data["geo"] = geo
    path.write_text(json.dumps(data))
    assert main(["solve", "--instance", str(path), "-K", "3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{field}=" in err[0]


def test_cli_plan_exports_every_format_and_refuses_bad_input(tmp_path, capsys):
    base = ["plan", "--instance", "scattered", "--seed", "3", "-K", "6", "--origin", "-33.95,151.35", "--cell-size-m", "40"]
    for suffix in (".plan", ".waypoints", ".geojson", ".kml"):
        assert main(base + ["--export", str(tmp_path / f"m{suffix}")]) == 0
        assert len(read_mission(tmp_path / f"m{suffix}")) == 6
    out = capsys.readouterr().out
    assert "33.9" in out and "S 151." in out and "bearing" in out
    assert main(base + ["--export", str(tmp_path / "m.txt"), "--format", "geojson"]) == 0
    assert json.loads((tmp_path / "m.txt").read_text())["type"] == "FeatureCollection"
    assert main(base[:-4] + ["--export", str(tmp_path / "x.plan")]) == 2                 # no position on Earth
    assert main(base + ["--export", str(tmp_path / "m.csv")]) == 2                        # unknown suffix
    assert main(base[:-2] + ["--cell-size-m", "0", "--export", str(tmp_path / "x.plan")]) == 2
    assert main(["solve", "--instance", "scattered", "-K", "3", "--origin", "54,7,3"]) == 2
    capsys.readouterr()
    assert main(["solve"] + base[1:] + ["--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["waypoints_geo"]) == 6 and all(-34.1 < w["lat"] < -33.8 for w in data["waypoints_geo"])


def test_instance_file_keeps_its_geo_section(tmp_path):
    sc = _scenario(ORIGINS[1], cell_m=75.0)
    back = load_scenario(save_scenario(sc, tmp_path / "g.json"))
    assert back.geo is not None and back.geo.origin == ORIGINS[1]
    assert back.geo.metres_per_unit == pytest.approx(75.0 / sc.cell_size)
    assert back.geo.altitude_m == 120.0


def test_a_simulated_mission_exports_every_step(tmp_path):
    from uavsearch.planning import make_planner, simulate

    sc = _scenario(ORIGINS[0])
    r = simulate(sc, make_planner("greedy"), steps=12)
    wps = mission_waypoints(r, sc)
    assert len(wps) == sum(p is not None for p in r.positions) == 12
    path = write_mission(tmp_path / "mission.kml", wps, sc)
    back = np.array(read_mission(path))
    assert back.shape == (12, 3)
    assert main(["simulate", "--instance", "scattered", "--seed", "3", "--planner", "greedy", "--steps", "8",
                 "--origin", "54.2,-10.4", "--cell-size-m", "40", "--export", str(tmp_path / "sim.plan")]) == 0
    assert len(read_mission(tmp_path / "sim.plan")) == 8


def test_plan_writes_several_mission_files_from_one_solve_and_takes_the_team_flags(tmp_path, capsys):
    base = ["plan", "--instance", "scattered", "--seed", "3", "-K", "4", "--origin", "-33.95,151.35", "--cell-size-m", "40"]
    a, b = tmp_path / "a.plan", tmp_path / "b.kml"
    assert main(base + ["--export", str(a), "--export", str(b)]) == 0
    assert a.exists() and b.exists()
    np.testing.assert_allclose(np.array(read_mission(a)), np.array(read_mission(b)), atol=1e-6)
    team = tmp_path / "team.geojson"
    assert main(base + ["--aircraft", "2", "--export", str(team)]) == 0
    assert (tmp_path / "team-a1.geojson").exists() and (tmp_path / "team-a2.geojson").exists()
    capsys.readouterr()
    assert main(base + ["--export", str(a), "--export", str(a)]) == 2
    assert "names one file twice" in capsys.readouterr().err


def test_start_time_gives_geojson_and_kml_waypoints_absolute_utc_times(tmp_path, capsys):
    import xml.etree.ElementTree as ET

    base = ["plan", "--instance", "scattered", "--seed", "3", "-K", "4", "--origin", "54,7", "--cell-size-m", "40"]
    gj, kml = tmp_path / "m.geojson", tmp_path / "m.kml"
    assert main(base + ["--export", str(gj), "--export", str(kml), "--start-time", "2026-12-17T06:00:00+01:00"]) == 0
    pts = [f for f in json.loads(gj.read_text())["features"] if f["geometry"]["type"] == "Point"]
    assert [f["properties"]["utc"] for f in pts][:2] == ["2026-12-17T05:00:20Z", "2026-12-17T05:00:40Z"]
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    whens = [pm.find("k:TimeStamp/k:when", ns).text for pm in ET.parse(kml).getroot().iterfind(".//k:Placemark", ns)
             if pm.find("k:Point", ns) is not None]
    assert whens == [f["properties"]["utc"] for f in pts]
    foot = [f["properties"]["utc"] for f in json.loads(gj.read_text())["features"]
            if f["properties"].get("kind") == "footprint"]
    assert foot == whens                                # each footprint carries its waypoint's time
    capsys.readouterr()
    assert main(base + ["--export", str(gj), "--start-time", "2026-12-17T06:00:00"]) == 2   # no zone: refused
    assert "start_time" in capsys.readouterr().err


@pytest.mark.parametrize("suffix", [".geojson", ".kml"])
def test_footprints_and_searched_area_are_gis_polygons_gdal_reads(tmp_path, suffix):
    """Each waypoint's field of view (the disc of Definition 3.1) and their union, read back by GDAL (pyogrio),
    not by the writer: one polygon per waypoint, of the disc's area, centred on its waypoint, and a searched area
    no larger than the footprints together and no smaller than the largest one."""
    pyogrio = pytest.importorskip("pyogrio")
    shapely = pytest.importorskip("shapely")
    import pyproj

    sc = _scenario(ORIGINS[1])
    walk = solve(build_problem(sc, 8), "bnb").walk
    wps = walk_waypoints(walk, sc)
    path = write_mission(tmp_path / f"m{suffix}", wps, sc)
    geoms = []
    for name, _ in pyogrio.list_layers(path):
        _, _, wkb, _ = pyogrio.raw.read(path, layer=name)
        geoms += [shapely.from_wkb(g) for g in wkb]
    polys = [g for g in geoms if g.geom_type == "Polygon"]
    multi = [g for g in geoms if g.geom_type == "MultiPolygon"]
    assert len(polys) == len(wps) and len(multi) == 1
    geod = pyproj.Geod(ellps="WGS84")
    r_m = sc.sensor.fov_radius * sc.geo.metres_per_unit
    disc = math.pi * r_m ** 2
    for w, poly in zip(wps, polys):
        area, _ = geod.geometry_area_perimeter(poly)
        assert area == pytest.approx(disc, rel=0.01)     # counter-clockwise (positive) and the disc's size
        _, _, d = geod.inv(w.lon, w.lat, poly.centroid.x, poly.centroid.y)
        assert d < 0.01 * r_m                            # centred on its waypoint
    union, _ = geod.geometry_area_perimeter(multi[0])
    assert disc * 0.99 <= union <= len(wps) * disc * 1.01
    assert multi[0].buffer(1e-9).contains(shapely.ops.unary_union(polys).buffer(-1e-7))


def test_the_probability_map_is_a_georeferenced_geotiff_gdal_reads(tmp_path, capsys):
    """A band per step, every cell where the map puts it on the Earth (through GDAL's own transform and CRS), the
    values of the map the stage plans on (a mission's: its belief after each step), times on the bands."""
    rasterio = pytest.importorskip("rasterio")
    import pyproj

    from uavsearch.field.raster import stage_maps

    sc = _scenario(ORIGINS[0], cell_m=80.0)
    out = tmp_path / "map.tif"
    base = ["plan", "--instance", "scattered", "--seed", "3", "-K", "4", "--origin", "-33.95,151.35",
            "--cell-size-m", "80", "--export", str(tmp_path / "m.plan"), "--start-time", "2026-12-17T06:00:00Z"]
    assert main(base + ["--raster", str(out)]) == 0
    assert "4 bands" in capsys.readouterr().out
    maps, steps = stage_maps(build_problem(sc, 4))
    with rasterio.open(out) as ds:
        assert (ds.count, ds.height, ds.width) == (4, *sc.shape)
        assert ds.descriptions == ("step 1", "step 2", "step 3", "step 4")
        assert ds.tags(2)["utc"] == "2026-12-17T06:00:40Z" and ds.tags()["unit"] == "probability per cell"
        to_ll = pyproj.Transformer.from_crs(pyproj.CRS.from_wkt(ds.crs.to_wkt()), "EPSG:4326", always_xy=True)
        for (iy, ix) in [(0, 0), (5, 17), (sc.shape[0] - 1, sc.shape[1] - 1)]:
            row = sc.shape[0] - 1 - iy                 # row 0 of the raster is the northern row
            e, n = ds.xy(row, ix)                      # the pixel's centre in the raster's CRS
            lon, lat = to_ll.transform(e, n)
            x, y = sc.geo.from_lonlat(lon, lat)
            assert math.hypot(x - (ix + 0.5) * sc.cell_size, y - (iy + 0.5) * sc.cell_size) < 1e-6
        for b, m in enumerate(maps, 1):
            assert np.array_equal(ds.read(b)[::-1], m)
            assert float(ds.tags(b)["mass"]) == pytest.approx(m.sum(), rel=1e-12)
    capsys.readouterr()
    assert main(base + ["--raster", str(tmp_path / "map.png")]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    sim = tmp_path / "mission.tif"
    assert main(["simulate", "--instance", "scattered", "--seed", "3", "-K", "3", "--steps", "5", "--origin",
                 "-33.95,151.35", "--cell-size-m", "80", "--raster", str(sim), "--aircraft", "2"]) == 0
    with rasterio.open(sim) as ds:
        assert ds.count == 5
        masses = [float(ds.tags(b)["mass"]) for b in range(1, 6)]
    assert all(a >= b for a, b in zip(masses, masses[1:])) and masses[-1] < 1  # mass seen is gone from the belief


def test_a_wpl_file_is_what_pymavlink_reads(tmp_path):
    """MAVLink's own Python loader (pymavlink's ``MAVWPLoader``, not our reader) reads the WPL file: home first in
    the absolute frame, then every waypoint as a NAV_WAYPOINT in the relative-altitude frame, where we put it."""
    mavwp = pytest.importorskip("pymavlink.mavwp")
    sc = _scenario(ORIGINS[0])
    wps = walk_waypoints(solve(build_problem(sc, 6), "bnb").walk, sc)
    path = write_mission(tmp_path / "m.waypoints", wps, sc)
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == len(wps) + 1
    home = loader.wp(0)
    assert (home.frame, home.command) == (0, 16)
    for w in wps:
        item = loader.wp(w.seq)
        assert (item.seq, item.frame, item.command) == (w.seq, 3, 16)
        assert abs(item.x - w.lat) < 1e-9 and abs(item.y - w.lon) < 1e-9 and item.z == pytest.approx(w.alt_m)
