"""An interactive map of a plan or a mission in one HTML file that works offline (Leaflet, no tiles).

Leaflet 1.9.4 (BSD-2-Clause, vendored from the npm package in ``static/``) is inlined, so the page needs
no network: no tile server, no CDN.  Layers, each of which can be switched off: the probability map
(an image of the map at the first step, or of what is left undetected after the mission), the target grid's cells, the sensor's
FOV discs, the path and its numbered steps (a tooltip gives step, time, position and true bearing).
On the Earth (the scenario has a ``geo`` section) the map is in latitude/longitude with a metric
scale; in the abstract mode it is in model units (``L.CRS.Simple``).

The page marks what a test (or a person) can check: the path is an SVG ``path`` of class
``uavsearch-path``, each step a marker of class ``uavsearch-step``, and ``document.body`` carries
``data-steps`` and ``data-ready="1"`` once the map is drawn.
"""

from __future__ import annotations

import base64
import html
import io
import json
import os
from importlib import resources
from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic

LEAFLET = "static/leaflet-1.9.4"


def _asset(name: str) -> str:
    return resources.files("uavsearch.field").joinpath(f"{LEAFLET}/{name}").read_text(encoding="utf-8")


def _png(prob: np.ndarray) -> str:
    """The map as a transparent-where-empty PNG data URI (viridis), north up."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import colormaps
    from PIL import Image

    vmax = max(float(prob.max()), 1e-300)
    rgba = colormaps["viridis"](prob / vmax)
    rgba[..., 3] = np.where(prob > 0, 0.35 + 0.6 * prob / vmax, 0.0)
    img = Image.fromarray((rgba[::-1] * 255).astype(np.uint8), "RGBA")       # row 0 of the map is south
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _points(scenario, steps_xy: list[tuple[int, float, float, float | None]]):
    """Steps as [lat, lng] (Earth) or [y, x] (model units), with their tooltip text."""
    geo = scenario.geo
    out = []
    for k, x, y, bearing in steps_xy:
        if geo is not None:
            lon, lat = geo.to_lonlat(x, y)
            pos = [float(lat), float(lon)]
            b = "-" if bearing is None else f"{bearing:05.1f} deg"
            text = (f"step {k}, t=+{k * geo.step_seconds:g} s<br>{float(lat):.6f}, {float(lon):.6f}<br>"
                    f"bearing {b}, alt {geo.altitude_m:g} m")
        else:
            pos = [float(y), float(x)]
            text = f"step {k}<br>x={x:.2f}, y={y:.2f}"
        out.append({"k": int(k), "pos": pos, "text": text})
    return out


#: a step marker's colour: the first step, the last, the others of one aircraft; a place several aircraft pass
FIRST, LAST, STEP, SHARED = "#1e90ff", "#dc143c", "#b22222", "#444444"


def _markers(tracks: list[dict], team: bool) -> list[dict]:
    """One marker per place, so none hides another: the steps (of any aircraft) at one position merged into one
    label (``1,7``; on a team map ``a1:3 a2:5`` where aircraft meet), its tooltip every step's text.  Each marker
    goes into the layer of the first track that passes there (``owner``)."""
    places: dict = {}
    order = []
    for j, tr in enumerate(tracks):
        n = len(tr["steps"])
        for i, st in enumerate(tr["steps"]):
            key = (round(st["pos"][0], 9), round(st["pos"][1], 9))
            if key not in places:
                places[key] = []
                order.append(key)
            places[key].append((j, i, n, st))
    out = []
    for key in order:
        here = places[key]
        tracks_here = sorted({j for j, *_ in here})
        if team and len(tracks_here) > 1:
            label = " ".join(f"a{j + 1}:" + ",".join(str(st["k"]) for jj, _, _, st in here if jj == j) for j in tracks_here)
            colour = SHARED
        else:
            label = ",".join(str(st["k"]) for *_, st in here)
            if team:
                colour = tracks[tracks_here[0]]["colour"]
            else:
                first = any(i == 0 for _, i, _, _ in here)
                last = any(i == n - 1 for _, i, n, _ in here)
                colour = FIRST if first else LAST if last else STEP
        text = "<br>".join((tracks[j]["label"] + ", " if team else "") + st["text"] for j, _, _, st in here)
        out.append({"owner": tracks_here[0], "pos": here[0][3]["pos"], "label": label, "colour": colour, "text": text})
    return out


def _corner(scenario, x: float, y: float) -> list[float]:
    if scenario.geo is None:
        return [float(y), float(x)]
    lon, lat = scenario.geo.to_lonlat(x, y)
    return [float(lat), float(lon)]


#: a single aircraft's track: black path, orange FOV discs (blue first and red last step markers)
SINGLE = ("path", "#111111", "#e67e00")


def page(scenario, tracks, prob: np.ndarray, title: str, team: bool = False) -> str:
    """The HTML text.  ``tracks`` is ``[(label, path colour, FOV colour, steps), ...]``, ``steps`` being
    ``[(step, x, y, bearing or None), ...]`` in flying order; a ``team`` map has one layer set per aircraft
    and step markers in the aircraft's colour."""
    ny, nx = scenario.shape
    cs = scenario.cell_size
    w, h = scenario.extent
    geo = scenario.geo
    every = max(1, max(nx, ny) // 60)                       # at most ~60 grid lines a side
    grid = ([[_corner(scenario, ix * cs, 0), _corner(scenario, ix * cs, h)] for ix in range(0, nx + 1, every)]
            + [[_corner(scenario, 0, iy * cs), _corner(scenario, w, iy * cs)] for iy in range(0, ny + 1, every)])
    data = {
        "earth": geo is not None,
        "bounds": [_corner(scenario, 0, 0), _corner(scenario, w, h)],
        "image": _png(prob),
        "grid": grid,
        "tracks": [{"label": label, "colour": colour, "fov_colour": fov, "steps": _points(scenario, st)}
                   for label, colour, fov, st in tracks],
        "team": team,
        # FOV radius in metres on the Earth (L.circle), in model units otherwise
        "fov": scenario.sensor.fov_radius * (geo.metres_per_unit if geo is not None else 1.0),
        "title": title,
    }
    data["markers"] = _markers(data["tracks"], team)
    return TEMPLATE.format(title=html.escape(title), css=_asset("leaflet.css"), js=_asset("leaflet.js"),
                           data=json.dumps(data).replace("</", "<\\/"), app=APP)


def write_html_map(path: str | os.PathLike, scenario, walk=None, result=None, title: str = "") -> Path:
    """Write the map of a planned walk or of a simulated mission (``result``), whole or not at all."""
    if (walk is None) == (result is None):
        raise ValueError("give a walk or a mission result")
    from .missionfile import mission_steps, walk_steps

    if walk is not None:
        steps, prob = walk_steps(walk, scenario.geo), scenario.map_at(1)
    else:
        steps = mission_steps(result, scenario.geo)
        prob = result.maps[-1] if result.maps else scenario.prior
    return write_text_atomic(path, page(scenario, [(*SINGLE, steps)], np.asarray(prob, dtype=float),
                                        title or scenario.name), field="html")


def write_team_html_map(path: str | os.PathLike, scenario, walks=None, result=None, title: str = "") -> Path:
    """The map of a team's stage (``walks``, one per aircraft) or mission (a team mission ``result``), each
    aircraft in its colour; whole or not at all."""
    if (walks is None) == (result is None):
        raise ValueError("give the walks or a team mission result")
    from .missionfile import mission_steps, walk_steps
    from .plots import TEAM_COLOURS

    if walks is not None:
        steps = [walk_steps(w, scenario.geo) for w in walks]
        prob = scenario.map_at(1)
    else:
        steps = [mission_steps(result.of_aircraft(j), scenario.geo) for j in range(result.aircraft)]
        prob = result.final_map if result.final_map is not None else scenario.prior
    # white is the second team colour of the figures; on the light page background it would not show
    colours = [c if c != "#ffffff" else "#1f3a93" for c in TEAM_COLOURS]
    tracks = [(f"aircraft {j + 1}", colours[j % len(colours)], colours[j % len(colours)], st)
              for j, st in enumerate(steps)]
    return write_text_atomic(path, page(scenario, tracks, np.asarray(prob, dtype=float), title or scenario.name,
                                        team=True), field="html")


TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>{css}</style>
<style>
html, body {{ height: 100%; margin: 0; font-family: sans-serif; }}
#map {{ position: absolute; top: 0; bottom: 0; width: 100%; background: #e4e9ef; }}
.uavsearch-prob {{ image-rendering: pixelated; }}
.uavsearch-legend {{ background: rgba(255,255,255,0.9); padding: 6px 8px; font-size: 12px; line-height: 1.5; }}
.uavsearch-legend span {{ display: inline-block; width: 14px; height: 3px; margin-right: 6px; vertical-align: middle; }}
.uavsearch-num {{ color: white; font-size: 10px; font-weight: bold; text-align: center; line-height: 16px; }}
</style></head>
<body data-ready="0">
<div id="map"></div>
<script>{js}</script>
<script id="uavsearch-data" type="application/json">{data}</script>
<script>{app}</script>
</body></html>
"""

APP = r"""
(function () {
  var d = JSON.parse(document.getElementById('uavsearch-data').textContent);
  var map = L.map('map', d.earth ? {} : {crs: L.CRS.Simple, minZoom: -5});
  var bounds = L.latLngBounds(d.bounds);
  map.fitBounds(bounds);                       // a view first: circles and markers need one to be placed
  var prob = L.imageOverlay(d.image, bounds, {opacity: 0.95, className: 'uavsearch-prob'}).addTo(map);
  var grid = L.layerGroup(d.grid.map(function (g) {
    return L.polyline(g, {color: '#8a94a6', weight: 0.5, opacity: 0.7, interactive: false});
  })).addTo(map);
  var overlays = {'probability map': prob, 'target grid': grid};
  var paths = [], total = 0;
  d.tracks.forEach(function (tr) {
    var name = d.team ? ' (' + tr.label + ')' : '';
    var fov = L.layerGroup(tr.steps.map(function (s) {
      return L.circle(s.pos, {radius: d.fov, color: tr.fov_colour, weight: 1.5, fill: false, interactive: false});
    })).addTo(map);
    var path = L.polyline(tr.steps.map(function (s) { return s.pos; }),
                          {color: tr.colour, weight: 3, smoothFactor: 0, noClip: true, className: 'uavsearch-path'}).addTo(map);
    var j = d.tracks.indexOf(tr);
    var steps = L.layerGroup(d.markers.filter(function (mk) { return mk.owner === j; }).map(function (mk) {
      var width = Math.max(16, 7 * mk.label.length + 6);
      var m = L.marker(mk.pos, {icon: L.divIcon({className: 'uavsearch-step', iconSize: [width, 16],
        html: '<div class="uavsearch-num" style="background:' + mk.colour + ';border-radius:8px">' + mk.label + '</div>'})});
      return m.bindTooltip(mk.text);
    })).addTo(map);
    overlays['sensor FOV' + name] = fov;
    overlays[(d.team ? tr.label : 'path')] = path;
    overlays['steps' + name] = steps;
    paths.push(path);
    total += tr.steps.length;
  });
  L.control.layers(null, overlays, {collapsed: false}).addTo(map);
  if (d.earth) { L.control.scale({imperial: false}).addTo(map); }
  var legend = L.control({position: 'bottomright'});
  legend.onAdd = function () {
    var div = L.DomUtil.create('div', 'uavsearch-legend');
    var keys = d.team
      ? d.tracks.map(function (tr) { return '<span style="background:' + tr.colour + '"></span>' + tr.label + ' (path, FOV, steps)<br>'; }).join('')
      : '<span style="background:#111"></span>path<br>' +
        '<span style="background:#e67e00"></span>sensor FOV<br>' +
        '<span style="background:#1e90ff;height:10px;width:10px;border-radius:5px"></span>first step ' +
        '<span style="background:#dc143c;height:10px;width:10px;border-radius:5px"></span>last step<br>';
    div.innerHTML = '<b>' + d.title.replace(/</g, '&lt;') + '</b><br>' + keys +
      'probability: dark (low) to yellow (high)' + (d.earth ? '' : '<br>model units, y north');
    return div;
  };
  legend.addTo(map);
  var all = L.featureGroup(paths);
  map.fitBounds(total ? all.getBounds().pad(0.6) : bounds);
  document.body.setAttribute('data-steps', String(total));
  document.body.setAttribute('data-markers', String(d.markers.length));
  document.body.setAttribute('data-tracks', String(d.tracks.length));
  document.body.setAttribute('data-ready', '1');
})();
"""
