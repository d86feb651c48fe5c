"""Georeferencing: the model's length units placed on the Earth, with pyproj.

The model works in abstract length units: cell ``(ix, iy)`` spans ``[ix, ix + 1) * cell_size`` east and
``[iy, iy + 1) * cell_size`` north of the grid's south-west corner, and one time step is the unit of
time.  A :class:`GeoReference` says where that corner is, how many metres one length unit is, how long
a time step lasts and at what altitude the aircraft flies:

* ``origin`` (latitude, longitude of the south-west corner, WGS 84): positions are mapped through a local
  azimuthal equidistant projection centred on the corner (``+proj=aeqd``), a tangent plane whose
  distances and azimuths from the corner are exact; or
* ``crs`` and ``origin_xy``: a projected CRS (e.g. ``EPSG:32632``, UTM 32N) and the corner's easting and
  northing in it; the grid's axes are that CRS's axes (grid north, not true north).

Bearings are always true: degrees clockwise from true north, from the geodesic between consecutive
waypoints (``pyproj.Geod``, WGS 84), so the grid convergence of a UTM zone is accounted for.

>>> g = GeoReference(origin=(54.0, 7.5), metres_per_unit=100.0, step_seconds=20.0, altitude_m=150.0)
>>> lon, lat = g.to_lonlat(10.0, 0.0)             # 1 km east of the corner
>>> round(float(lat), 5), round(float(lon), 5)
(54.0, 7.51525)
>>> [abs(round(float(v), 6)) for v in g.from_lonlat(lon, lat)]
[10.0, 0.0]
>>> round(g.bearing((0.0, 0.0), (0.0, 10.0)), 6)   # due north
0.0
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

from ..errors import InputError

KNOT = 1852.0 / 3600.0      # m/s
#: bounds of the geo fields (metres per model unit, seconds per step)
MAX_METRES_PER_UNIT = 1e5
MAX_STEP_SECONDS = 86400.0


def _finite(value: Any, name: str, lo: float | None = None, hi: float | None = None, positive: bool = False) -> float:
    """A finite number (NumPy's too, not a bool) in ``[lo, hi]``; ``positive``: > 0 (validate.number)."""
    from .. import validate

    if positive and (lo is None or lo <= 0):
        return validate.number(name, value, 0.0, hi, lo_open=True)
    return validate.number(name, value, lo, hi)


@dataclass(frozen=True, eq=False)
class GeoReference:
    """Where the grid is on the Earth, and the units of the model (see the module docstring)."""

    origin: tuple[float, float] | None = None          # (lat, lon) of the south-west corner, degrees
    metres_per_unit: float = 1.0                       # metres in one model length unit
    step_seconds: float = 20.0                         # duration of one time step
    altitude_m: float = 100.0                          # flight altitude above the home position
    crs: str | None = None                             # a projected CRS instead of the local tangent plane
    origin_xy: tuple[float, float] | None = None       # the corner's easting, northing in ``crs``
    home: tuple[float, float] | None = field(default=None)   # (lat, lon) of the launch point (default: the corner)

    def __post_init__(self) -> None:
        from .. import validate

        if self.crs is not None and not isinstance(self.crs, str):
            raise InputError("geo.crs", self.crs, "must be a string such as 'EPSG:32632'")
        if (self.origin is None) == (self.crs is None):
            raise InputError("geo", "origin/crs", "give either geo.origin (lat, lon) or geo.crs with geo.origin_xy")
        if self.origin is not None:
            lat, lon = validate.pair("geo.origin", self.origin, (-90.0, -180.0), (90.0, 180.0), names=("lat", "lon"))
            object.__setattr__(self, "origin", (lat, lon))
            if abs(lat) > 89.0:
                raise InputError("geo.origin.lat", lat, "is too close to a pole for a local tangent plane")
        else:
            if self.origin_xy is None:
                raise InputError("geo.origin_xy", None, "is required with geo.crs (the corner's easting, northing)")
            object.__setattr__(self, "origin_xy", validate.pair("geo.origin_xy", self.origin_xy, names=("x", "y")))
            import pyproj

            try:
                crs = pyproj.CRS.from_user_input(self.crs)
            except pyproj.exceptions.CRSError:
                raise InputError("geo.crs", self.crs, "is not a coordinate reference system pyproj knows") from None
            if not crs.is_projected:
                raise InputError("geo.crs", self.crs, "must be a projected CRS in metres (e.g. a UTM zone)")
        # bounded: a model unit above 100 km or a step above a day is a typo, and the local projection of a map
        # that large wraps round the globe (a 1e7 m cell put waypoint 1 at 29.3N 131.3E)
        for name, field_, lo, hi in (("metres_per_unit", "geo.cell_size_m", 1e-6, MAX_METRES_PER_UNIT),
                                     ("step_seconds", "geo.step_seconds", 1e-3, MAX_STEP_SECONDS),
                                     ("altitude_m", "geo.altitude_m", 0.0, 20000.0)):
            object.__setattr__(self, name, validate.number(field_, getattr(self, name), lo, hi))
        object.__setattr__(self, "home", validate.pair("geo.home", self.home, (-90.0, -180.0), (90.0, 180.0),
                                                       names=("lat", "lon"), allow_none=True))

    # -- projections ------------------------------------------------------------------------------------
    @cached_property
    def _crs(self):
        import pyproj

        if self.crs is not None:
            return pyproj.CRS.from_user_input(self.crs)
        lat, lon = self.origin
        return pyproj.CRS.from_proj4(f"+proj=aeqd +lat_0={lat!r} +lon_0={lon!r} +datum=WGS84 +units=m +no_defs")

    @cached_property
    def _forward(self):
        import pyproj

        return pyproj.Transformer.from_crs("EPSG:4326", self._crs, always_xy=True)

    @cached_property
    def _inverse(self):
        import pyproj

        return pyproj.Transformer.from_crs(self._crs, "EPSG:4326", always_xy=True)

    @cached_property
    def geod(self):
        import pyproj

        return pyproj.Geod(ellps="WGS84")

    @property
    def _offset(self) -> tuple[float, float]:
        return (0.0, 0.0) if self.origin_xy is None else (float(self.origin_xy[0]), float(self.origin_xy[1]))

    @property
    def projection(self):
        """The plane the model lies in, as a pyproj CRS in metres: the local tangent plane (``+proj=aeqd``
        centred on the corner) or ``crs``.  A raster of the map is georeferenced in it (field/raster.py)."""
        return self._crs

    @property
    def corner_m(self) -> tuple[float, float]:
        """The grid's south-west corner (model point (0, 0)) in :attr:`projection`'s metres."""
        return self._offset

    def to_lonlat(self, x, y):
        """Model coordinates (length units east and north of the corner) -> (lon, lat), degrees."""
        ox, oy = self._offset
        import numpy as np

        return self._inverse.transform(np.asarray(x) * self.metres_per_unit + ox,
                                       np.asarray(y) * self.metres_per_unit + oy)

    def from_lonlat(self, lon, lat):
        """(lon, lat) -> model coordinates."""
        ox, oy = self._offset
        e, n = self._forward.transform(lon, lat)
        return (e - ox) / self.metres_per_unit, (n - oy) / self.metres_per_unit

    def bearing(self, a: tuple[float, float], b: tuple[float, float]) -> float:
        """True bearing (degrees clockwise from north, 0..360) of the geodesic from model point ``a`` to ``b``."""
        lon1, lat1 = self.to_lonlat(*a)
        lon2, lat2 = self.to_lonlat(*b)
        az, _, _ = self.geod.inv(float(lon1), float(lat1), float(lon2), float(lat2))
        return float(az % 360.0)

    def distance_m(self, a: tuple[float, float], b: tuple[float, float]) -> float:
        lon1, lat1 = self.to_lonlat(*a)
        lon2, lat2 = self.to_lonlat(*b)
        return float(self.geod.inv(float(lon1), float(lat1), float(lon2), float(lat2))[2])

    def home_lonlat(self) -> tuple[float, float]:
        if self.home is not None:
            return float(self.home[1]), float(self.home[0])
        if self.origin is not None:
            return float(self.origin[1]), float(self.origin[0])
        lon, lat = self.to_lonlat(0.0, 0.0)
        return float(lon), float(lat)

    def speed_mps(self, speed_units_per_step: float) -> float:
        """The platform's ground speed in m/s for a model speed in length units per step."""
        return speed_units_per_step * self.metres_per_unit / self.step_seconds

    # -- the instance file ------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d: dict = {"cell_size_m": None, "step_seconds": self.step_seconds, "altitude_m": self.altitude_m}
        if self.origin is not None:
            d["origin"] = {"lat": self.origin[0], "lon": self.origin[1]}
        else:
            d["crs"] = self.crs
            d["origin_xy"] = {"x": self.origin_xy[0], "y": self.origin_xy[1]}
        if self.home is not None:
            d["home"] = {"lat": self.home[0], "lon": self.home[1]}
        return d


def format_latlon(lat: float, lon: float) -> str:
    """``54.012345N 7.512345E`` (six decimals: about 0.1 m)."""
    return f"{abs(lat):.6f}{'N' if lat >= 0 else 'S'} {abs(lon):.6f}{'E' if lon >= 0 else 'W'}"


def geo_from_dict(d: Any, cell_size: float, speed_units_per_step: float) -> GeoReference:
    """The ``geo`` section of an instance file (docs/instance-format.md).

    ``cell_size_m`` is the side of a cell in metres; the platform's speed may be given as ``speed_mps`` or
    ``speed_kn``, which sets the step duration (``step_seconds`` = lattice spacing / speed) unless
    ``step_seconds`` is given too, when the two must agree within 1 %.
    """
    if not isinstance(d, dict):
        raise InputError("geo", type(d).__name__, "must be a JSON object")
    known = {"origin", "crs", "origin_xy", "cell_size_m", "step_seconds", "altitude_m", "speed_mps", "speed_kn", "home"}
    extra = sorted(set(d) - known)
    if extra:
        raise InputError(f"geo.{extra[0]}", d[extra[0]], f"is not a geo field ({', '.join(sorted(known))})")
    if "cell_size_m" not in d:
        raise InputError("geo.cell_size_m", None, "is missing (the side of a cell in metres)")
    metres_per_unit = _finite(d["cell_size_m"], "geo.cell_size_m", positive=True) / cell_size
    speed = None
    if "speed_mps" in d and "speed_kn" in d:
        raise InputError("geo", "speed_mps/speed_kn", "give the speed in m/s or in knots, not both")
    if "speed_mps" in d:
        speed = _finite(d["speed_mps"], "geo.speed_mps", positive=True)
    elif "speed_kn" in d:
        speed = _finite(d["speed_kn"], "geo.speed_kn", positive=True) * KNOT
    step = d.get("step_seconds")
    if speed is not None:
        implied = speed_units_per_step * metres_per_unit / speed
        if step is None:
            step = implied
        elif abs(_finite(step, "geo.step_seconds", positive=True) - implied) > 0.01 * implied:
            raise InputError("geo.step_seconds", step, f"disagrees with the speed: a lattice step of "
                             f"{speed_units_per_step * metres_per_unit:g} m at {speed:g} m/s takes {implied:.3g} s")
    step = 20.0 if step is None else step

    def pair(key, a, b):
        v = d.get(key)
        if v is None:
            return None
        if not isinstance(v, dict) or a not in v or b not in v:
            raise InputError(f"geo.{key}", v, f"must be an object with {a!r} and {b!r}")
        return (v[a], v[b])

    return GeoReference(origin=pair("origin", "lat", "lon"), metres_per_unit=metres_per_unit, step_seconds=step,
                        altitude_m=d.get("altitude_m", 100.0), crs=d.get("crs"), origin_xy=pair("origin_xy", "x", "y"),
                        home=pair("home", "lat", "lon"))


def geo_to_dict(g: GeoReference, cell_size: float) -> dict:
    d = g.to_dict()
    d["cell_size_m"] = g.metres_per_unit * cell_size
    return d
