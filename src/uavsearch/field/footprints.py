"""Sensor footprints and the searched area on the Earth, as GIS polygons (shapely).

The footprint of a waypoint is the field of view of Definition 3.1, the disc of radius
``r = W / -ln(1 - eta)`` around the aircraft (``scenario.sensor.fov_radius``, model units), where the glimpse
probability is at least ``eta``; the searched area is the union of a mission's footprints on the ground (the
ground swept, not the drifting water: a cell of water seen twice is counted by the model, not by this polygon).

The geometry is made in the model's plane, where a disc is a disc, and each vertex is then projected to WGS 84
through the scenario's :class:`~uavsearch.scenario.geo.GeoReference`; rings are oriented as RFC 7946 asks
(exterior counter-clockwise).  Areas are in square metres of the model's plane (the local tangent plane or the
projected CRS).
"""

from __future__ import annotations

from dataclasses import dataclass

#: vertices of a footprint's ring (a 64-gon: its area is within 0.2 % of the disc's)
FOOTPRINT_VERTICES = 64


@dataclass(frozen=True)
class Footprint:
    seq: int                    # the waypoint's number
    step: int
    rings: list                 # [[(lon, lat), ...]]: one exterior ring, closed
    radius_m: float
    utc: str | None = None


def _shapely():
    try:
        import shapely  # noqa: F401
    except ImportError as exc:  # pragma: no cover - shapely comes with uavsearch[field]
        from ..errors import InputError

        raise InputError("export", "footprints", 'need shapely: pip install "uavsearch[field]"') from exc
    import shapely.geometry
    import shapely.ops

    return shapely


def _disc(x: float, y: float, r: float):
    shapely = _shapely()
    return shapely.geometry.Point(x, y).buffer(r, quad_segs=FOOTPRINT_VERTICES // 4)


def _to_lonlat(geom, geo):
    shapely = _shapely()
    from shapely.geometry.polygon import orient

    def project(xy):
        import numpy as np

        lon, lat = geo.to_lonlat(xy[:, 0], xy[:, 1])
        return np.column_stack([lon, lat])

    out = shapely.transform(geom, project)
    if out.geom_type == "Polygon":
        return orient(out, 1.0)
    return shapely.geometry.MultiPolygon([orient(p, 1.0) for p in out.geoms])


def _rings(poly) -> list:
    return [[(float(x), float(y)) for x, y in poly.exterior.coords]] + \
        [[(float(x), float(y)) for x, y in ring.coords] for ring in poly.interiors]


def footprints(wps, scenario) -> list[Footprint]:
    """One footprint per waypoint of ``wps`` (:class:`~uavsearch.field.missionfile.GeoWaypoint`)."""
    geo, r = scenario.geo, scenario.sensor.fov_radius
    return [Footprint(w.seq, w.step, _rings(_to_lonlat(_disc(w.x, w.y, r), geo)), r * geo.metres_per_unit, w.utc)
            for w in wps]


@dataclass(frozen=True)
class SearchedArea:
    polygons: list              # [rings, ...] of each polygon: [[(lon, lat), ...] exterior, holes ...]
    area_m2: float
    waypoints: int


def searched_area(wps, scenario) -> SearchedArea:
    """The union of the footprints of ``wps``: the ground the sensor covered, as one or more polygons."""
    shapely = _shapely()
    geo, r = scenario.geo, scenario.sensor.fov_radius
    union = shapely.ops.unary_union([_disc(w.x, w.y, r) for w in wps])
    area = float(union.area) * geo.metres_per_unit ** 2
    ll = _to_lonlat(union, geo)
    polys = [ll] if ll.geom_type == "Polygon" else list(ll.geoms)
    return SearchedArea([_rings(p) for p in polys], area, len(wps))


__all__ = ["FOOTPRINT_VERTICES", "Footprint", "SearchedArea", "footprints", "searched_area"]
