"""Mission files an autopilot or a map loads: QGroundControl ``.plan``, ``QGC WPL 110``, GeoJSON and KML.

A planned walk (one stage) or a simulated mission (every step flown) becomes a list of
:class:`GeoWaypoint` (latitude, longitude, altitude, time, true bearing) through the scenario's
:class:`~uavsearch.scenario.geo.GeoReference`; the writers put that list into each format and the
readers read it back (the tests check every waypoint round-trips to within 0.1 m).

What the files assume of the autopilot (docs/field.md has the whole list):

* altitudes are relative to the home position (MAVLink frame ``MAV_FRAME_GLOBAL_RELATIVE_ALT`` = 3,
  QGC ``AltitudeMode`` 1); the home position is the launch point of the instance (``geo.home``, default
  the grid's south-west corner) at altitude 0;
* every waypoint is ``MAV_CMD_NAV_WAYPOINT`` (16) with no hold time and an acceptance radius of a tenth of
  the lattice spacing, so a fixed wing flies through it; the first item of a ``.plan`` sets the cruise
  speed (``MAV_CMD_DO_CHANGE_SPEED``, 178, ground speed) and ``cruiseSpeed`` says it too;
* no take-off or landing item: the aircraft is airborne when the mission starts, as in the paper.
"""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass
from pathlib import Path

from ..atomic import write_text_atomic
from ..errors import InputError

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_GLOBAL = 0
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_TYPE = {"fixed-wing": 1, "rotary-wing": 2}          # MAV_TYPE_FIXED_WING, MAV_TYPE_QUADROTOR
KML_NS = "http://www.opengis.net/kml/2.2"

#: --format choices and the file suffixes that imply them
FORMATS = {"plan": (".plan",), "wpl": (".waypoints", ".wpl", ".txt"), "geojson": (".geojson", ".json"),
           "kml": (".kml",)}


@dataclass(frozen=True)
class GeoWaypoint:
    seq: int                    # 1, 2, ... in flying order
    step: int                   # planning step k (a walk) or mission time step t
    lat: float
    lon: float
    alt_m: float                # above home
    time_s: float               # since the stage (or mission) began
    bearing_deg: float | None   # true bearing of the step into this waypoint; None at a free first waypoint
    x: float                    # model coordinates, for reference
    y: float
    utc: str | None = None      # absolute time (ISO 8601, UTC) when the mission's start time is given


def require_geo(scenario):
    if scenario.geo is None:
        raise InputError("origin", None, "mission files need positions on the Earth: give --origin LAT,LON and "
                                         "--cell-size-m, or a geo section in the instance (docs/instance-format.md)")
    return scenario.geo


def walk_steps(walk, geo=None) -> list[tuple[int, float, float, float | None]]:
    """``(step, x, y, true bearing or None)`` of each waypoint of a planned walk (no bearing without ``geo``)."""
    return [(w.k, w.x, w.y, walk.bearing(w, geo) if geo is not None else None) for w in walk.waypoints]


def mission_steps(result, geo=None) -> list[tuple[int, float, float, float | None]]:
    """The same for a simulated mission, one per time step flown (relocation steps left out; the bearing of the
    step from the previous waypoint, none after a relocation or a hover)."""
    out, prev = [], None
    for t, pos in enumerate(result.positions, 1):
        if pos is None:
            prev = None
            continue
        x, y = float(pos[0]), float(pos[1])
        moved = prev is not None and (abs(prev[0] - x) > 1e-9 or abs(prev[1] - y) > 1e-9)
        out.append((t, x, y, geo.bearing(prev, (x, y)) if moved and geo is not None else None))
        prev = (x, y)
    return out


def parse_start_time(text: str):
    """An ISO 8601 time with its zone (``2026-12-17T06:00:00Z``, ``...+01:00``) as an aware UTC datetime; a time
    without a zone is refused (it would be read in whatever zone the machine is in)."""
    import datetime as dt

    try:
        t = dt.datetime.fromisoformat(text.strip()) if isinstance(text, str) else None
    except ValueError:
        t = None
    if t is None:
        raise InputError("start_time", text, "must be an ISO 8601 time such as 2026-12-17T06:00:00Z")
    if t.tzinfo is None:
        raise InputError("start_time", text, "needs its time zone (Z for UTC, or an offset such as +01:00)")
    return t.astimezone(dt.UTC)


def _on_earth(steps, geo, start=None) -> list[GeoWaypoint]:
    import datetime as dt

    out = []
    for i, (t, x, y, bearing) in enumerate(steps, 1):
        lon, lat = geo.to_lonlat(x, y)
        secs = t * geo.step_seconds
        utc = None
        if start is not None:
            utc = (start + dt.timedelta(seconds=secs)).isoformat(timespec="seconds").replace("+00:00", "Z")
        out.append(GeoWaypoint(i, t, float(lat), float(lon), geo.altitude_m, secs, bearing, x, y, utc))
    return out


def walk_waypoints(walk, scenario, start_time=None) -> list[GeoWaypoint]:
    """The waypoints of a planned walk (one stage), in flying order; ``start_time`` (an aware datetime, step 0)
    gives each its absolute time."""
    geo = require_geo(scenario)
    return _on_earth(walk_steps(walk, geo), geo, start_time)


def mission_waypoints(result, scenario, start_time=None) -> list[GeoWaypoint]:
    """The waypoints of a simulated mission, one per time step flown (relocation steps left out)."""
    geo = require_geo(scenario)
    return _on_earth(mission_steps(result, geo), geo, start_time)


# -- writers ------------------------------------------------------------------------------------------------

def plan_text(wps: list[GeoWaypoint], scenario) -> str:
    """A QGroundControl plan (JSON, ``fileType`` "Plan", version 1; mission version 2)."""
    geo = require_geo(scenario)
    home_lon, home_lat = geo.home_lonlat()
    speed = geo.speed_mps(scenario.platform.speed)
    accept = 0.1 * scenario.platform.spacing * geo.metres_per_unit
    items = [{"type": "SimpleItem", "autoContinue": True, "command": MAV_CMD_DO_CHANGE_SPEED, "doJumpId": 1,
              "frame": MAV_FRAME_MISSION, "params": [1, speed, -1, 0, 0, 0, 0]}]
    for w in wps:
        items.append({"type": "SimpleItem", "autoContinue": True, "command": MAV_CMD_NAV_WAYPOINT,
                      "doJumpId": len(items) + 1, "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                      "params": [0, accept, 0, None, w.lat, w.lon, w.alt_m], "Altitude": w.alt_m,
                      "AltitudeMode": 1, "AMSLAltAboveTerrain": None})
    plan = {
        "fileType": "Plan", "version": 1, "groundStation": "uavsearch",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {"version": 2, "firmwareType": 12, "vehicleType": MAV_TYPE[scenario.platform.kind],
                    "cruiseSpeed": speed, "hoverSpeed": speed, "globalPlanAltitudeMode": 1,
                    "plannedHomePosition": [home_lat, home_lon, 0], "items": items},
    }
    return json.dumps(plan, indent=2)


def wpl_text(wps: list[GeoWaypoint], scenario) -> str:
    """``QGC WPL 110`` (Mission Planner, QGroundControl): tab-separated; line 0 is home (absolute frame)."""
    geo = require_geo(scenario)
    home_lon, home_lat = geo.home_lonlat()
    accept = 0.1 * scenario.platform.spacing * geo.metres_per_unit

    def line(i, current, frame, cmd, p, lat, lon, alt):
        cols = [str(i), str(current), str(frame), str(cmd), *(f"{v:.8f}" for v in p), f"{lat:.10f}", f"{lon:.10f}",
                f"{alt:.6f}", "1"]
        return "\t".join(cols)

    lines = ["QGC WPL 110", line(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, (0, 0, 0, 0), home_lat, home_lon, 0.0)]
    for w in wps:
        lines.append(line(w.seq, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT, MAV_CMD_NAV_WAYPOINT, (0, accept, 0, 0),
                          w.lat, w.lon, w.alt_m))
    return "\n".join(lines) + "\n"


def geojson_text(wps: list[GeoWaypoint], scenario) -> str:
    """GeoJSON (RFC 7946: WGS 84 longitude, latitude[, altitude]): the path as a LineString, each waypoint as a
    Point with its step, time and bearing, each waypoint's sensor footprint as a Polygon and the searched area
    (their union) as a MultiPolygon (:mod:`.footprints`); ``properties.kind`` tells the four apart."""
    from .footprints import footprints, searched_area

    coords = [[w.lon, w.lat, w.alt_m] for w in wps]
    feats = [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords},
              "properties": {"kind": "path", "name": f"{scenario.name} search path", "waypoints": len(wps),
                             "altitude_reference": "home"}}]
    for w in wps:
        props = {k: v for k, v in asdict(w).items() if k not in ("lat", "lon") and not (k == "utc" and v is None)}
        feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": [w.lon, w.lat, w.alt_m]},
                      "properties": {"kind": "waypoint", **props}})
    for f in footprints(wps, scenario):
        props = {"kind": "footprint", "seq": f.seq, "step": f.step, "radius_m": f.radius_m,
                 **({"utc": f.utc} if f.utc is not None else {})}
        feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": _json_rings(f.rings)},
                      "properties": props})
    area = searched_area(wps, scenario)
    feats.append({"type": "Feature",
                  "geometry": {"type": "MultiPolygon", "coordinates": [_json_rings(p) for p in area.polygons]},
                  "properties": {"kind": "searched area", "name": "searched area (union of the footprints)",
                                 "area_m2": area.area_m2, "area_km2": area.area_m2 / 1e6, "waypoints": area.waypoints}})
    return json.dumps({"type": "FeatureCollection", "features": feats}, indent=1)


def _json_rings(rings) -> list:
    return [[[round(lon, 10), round(lat, 10)] for lon, lat in ring] for ring in rings]


def _kml_polygon(parent, q, rings) -> None:
    poly = ET.SubElement(parent, q("Polygon"))
    ET.SubElement(poly, q("tessellate")).text = "1"
    for n, ring in enumerate(rings):
        bound = ET.SubElement(poly, q("outerBoundaryIs" if n == 0 else "innerBoundaryIs"))
        lr = ET.SubElement(bound, q("LinearRing"))
        ET.SubElement(lr, q("coordinates")).text = " ".join(f"{lon:.10f},{lat:.10f}" for lon, lat in ring)


def kml_text(wps: list[GeoWaypoint], scenario) -> str:
    """KML 2.2: the path as a LineString, one Placemark per waypoint (altitude relative to ground), a folder of
    the sensor footprints (Polygons, with their TimeStamp when the start time is given) and the searched area (a
    MultiGeometry of Polygons)."""
    ET.register_namespace("", KML_NS)
    q = lambda tag: f"{{{KML_NS}}}{tag}"  # noqa: E731
    kml = ET.Element(q("kml"))
    doc = ET.SubElement(kml, q("Document"))
    ET.SubElement(doc, q("name")).text = f"{scenario.name} search path"
    pm = ET.SubElement(doc, q("Placemark"))
    ET.SubElement(pm, q("name")).text = "path"
    ls = ET.SubElement(pm, q("LineString"))
    ET.SubElement(ls, q("altitudeMode")).text = "relativeToGround"
    ET.SubElement(ls, q("coordinates")).text = " ".join(f"{w.lon:.10f},{w.lat:.10f},{w.alt_m:g}" for w in wps)
    for w in wps:
        p = ET.SubElement(doc, q("Placemark"))
        ET.SubElement(p, q("name")).text = f"k={w.step}"
        b = "-" if w.bearing_deg is None else f"{w.bearing_deg:.1f}"
        ET.SubElement(p, q("description")).text = f"step {w.step}, t=+{w.time_s:g} s, bearing {b} deg"
        if w.utc is not None:
            ET.SubElement(ET.SubElement(p, q("TimeStamp")), q("when")).text = w.utc
        pt = ET.SubElement(p, q("Point"))
        ET.SubElement(pt, q("altitudeMode")).text = "relativeToGround"
        ET.SubElement(pt, q("coordinates")).text = f"{w.lon:.10f},{w.lat:.10f},{w.alt_m:g}"
    from .footprints import footprints, searched_area

    folder = ET.SubElement(doc, q("Folder"))
    ET.SubElement(folder, q("name")).text = "sensor footprints"
    for f in footprints(wps, scenario):
        p = ET.SubElement(folder, q("Placemark"))
        ET.SubElement(p, q("name")).text = f"footprint k={f.step}"
        ET.SubElement(p, q("description")).text = f"field of view at waypoint {f.seq}, radius {f.radius_m:.4g} m"
        if f.utc is not None:
            ET.SubElement(ET.SubElement(p, q("TimeStamp")), q("when")).text = f.utc
        _kml_polygon(p, q, f.rings)
    area = searched_area(wps, scenario)
    p = ET.SubElement(doc, q("Placemark"))
    ET.SubElement(p, q("name")).text = "searched area"
    ET.SubElement(p, q("description")).text = (f"union of the {area.waypoints} footprints: "
                                               f"{area.area_m2 / 1e6:.4g} km2")
    multi = ET.SubElement(p, q("MultiGeometry"))
    for rings in area.polygons:
        _kml_polygon(multi, q, rings)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(kml, encoding="unicode")


WRITERS = {"plan": plan_text, "wpl": wpl_text, "geojson": geojson_text, "kml": kml_text}


def format_of(path: str | os.PathLike, fmt: str | None = None) -> str:
    if fmt is not None:
        if fmt not in FORMATS:
            raise InputError("format", fmt, f"must be one of {', '.join(FORMATS)}")
        return fmt
    suffix = Path(path).suffix.lower()
    for name, suffixes in FORMATS.items():
        if suffix in suffixes:
            return name
    raise InputError("export", str(path), "has no mission-file suffix (.plan, .waypoints, .geojson, .kml); "
                                          "or give --format")


def check_waypoints(wps: list[GeoWaypoint], scenario=None, field: str = "export") -> None:
    """Refuse a mission an autopilot must not fly: a waypoint that is not finite or not on the globe, times that
    are not finite or do not increase, or (with the ``scenario``) consecutive waypoints whose distance on the
    ellipsoid disagrees with the map's by more than 5 % (a projection stretched or wrapped past its validity)."""
    import math

    for w in wps:
        if not (math.isfinite(w.lat) and math.isfinite(w.lon) and -90 <= w.lat <= 90 and -180 <= w.lon <= 180):
            raise InputError(field, f"waypoint {w.seq}", f"is not on the globe (lat {w.lat!r}, lon {w.lon!r}): "
                             "check geo.origin and geo.cell_size_m")
        if not (math.isfinite(w.alt_m) and math.isfinite(w.time_s)):
            raise InputError(field, f"waypoint {w.seq}", f"has altitude {w.alt_m!r} m, time {w.time_s!r} s")
    for a, b in zip(wps, wps[1:]):
        if not b.time_s > a.time_s:
            raise InputError(field, f"waypoint {b.seq}", f"time {b.time_s!r} s does not follow {a.time_s!r} s")
    geo = getattr(scenario, "geo", None)
    if geo is None:
        return
    for a, b in zip(wps, wps[1:]):
        model = math.hypot(b.x - a.x, b.y - a.y) * geo.metres_per_unit
        if model <= 0:
            continue
        ground = geo.distance_m((a.x, a.y), (b.x, b.y))
        if not (math.isfinite(ground) and abs(ground - model) <= 0.05 * model):
            raise InputError("geo.cell_size_m", geo.metres_per_unit,
                             f"the map is too large for its projection: waypoints {a.seq}-{b.seq} are {model:.4g} m "
                             f"apart on the map and {ground:.4g} m on the ground")


def write_mission(path: str | os.PathLike, wps: list[GeoWaypoint], scenario, fmt: str | None = None) -> Path:
    """Write ``wps`` as a mission file, whole or not at all; the format from ``fmt`` or the suffix.  The
    waypoints are checked first (:func:`check_waypoints`)."""
    if not wps:
        raise InputError("export", str(path), "there are no waypoints to write")
    check_waypoints(wps, scenario)
    return write_text_atomic(path, WRITERS[format_of(path, fmt)](wps, scenario), field="export")


def write_team_missions(path: str | os.PathLike, missions, fmt: str | None = None) -> list[Path]:
    """One mission file per aircraft, since an autopilot loads one: ``NAME-a1.ext``, ``NAME-a2.ext``, ... beside
    ``path`` = ``NAME.ext``; ``missions`` is ``[(waypoints, scenario), ...]`` in team order.

    All or none: every file's waypoints, format and place are checked before the first is written, and if a
    write fails the files this call already wrote are removed (no half mission)."""
    from ..atomic import check_output_path

    base = Path(path)
    targets = [base.with_name(f"{base.stem}-a{j}{base.suffix}") for j in range(1, len(missions) + 1)]
    for target, (wps, sc) in zip(targets, missions):
        if not wps:
            raise InputError("export", str(target), "there are no waypoints to write")
        format_of(target, fmt)
        check_waypoints(wps, sc)
        check_output_path(target, field="export")
    written: list[Path] = []
    try:
        for target, (wps, sc) in zip(targets, missions):
            written.append(write_mission(target, wps, sc, fmt))
    except BaseException:
        for done in written:
            done.unlink(missing_ok=True)
        raise
    return written


# -- readers (round-trip tests, and for loading a plan back) ------------------------------------------------

def read_mission(path: str | os.PathLike, fmt: str | None = None) -> list[tuple[float, float, float]]:
    """The waypoints of a mission file as ``(lat, lon, alt)``, in flying order (home and speed items left out)."""
    fmt = format_of(path, fmt)
    text = Path(path).read_text(encoding="utf-8")
    if fmt == "plan":
        data = json.loads(text)
        if data.get("fileType") != "Plan":
            raise InputError("plan", str(path), "is not a QGroundControl plan (fileType)")
        return [(it["params"][4], it["params"][5], it["params"][6]) for it in data["mission"]["items"]
                if it.get("command") == MAV_CMD_NAV_WAYPOINT]
    if fmt == "wpl":
        lines = text.splitlines()
        if not lines or not lines[0].startswith("QGC WPL 110"):
            raise InputError("wpl", str(path), "does not start with 'QGC WPL 110'")
        rows = [ln.split("\t") for ln in lines[1:] if ln.strip()]
        return [(float(r[8]), float(r[9]), float(r[10])) for r in rows if int(r[0]) > 0 and int(r[3]) == 16]
    if fmt == "geojson":
        data = json.loads(text)
        pts = [f for f in data["features"] if f["geometry"]["type"] == "Point"]
        pts.sort(key=lambda f: f["properties"]["seq"])
        return [(f["geometry"]["coordinates"][1], f["geometry"]["coordinates"][0], f["geometry"]["coordinates"][2])
                for f in pts]
    root = ET.fromstring(text)
    ns = {"k": KML_NS}
    out = []
    for pm in root.iterfind(".//k:Placemark", ns):
        pt = pm.find("k:Point/k:coordinates", ns)
        if pt is not None:
            lon, lat, alt = (float(v) for v in pt.text.strip().split(","))
            out.append((lat, lon, alt))
    return out
