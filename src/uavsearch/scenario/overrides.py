"""An instance by name or file, and the changes a planner asks of it (platform, sensor, coordinates, particles).

The command line's ``--instance``, ``--platform``, ``--relocation-speed``, ``--eta``, ``--fov-radius``,
``--sensor-w``, ``--origin``, ``--cell-size-m``, ``--altitude-m``, ``--speed-kn`` and ``--particles`` are these
two functions' arguments, so a Python caller gets the same instance as the command line::

    sc = with_overrides(open_instance("dense", seed=0), platform="rotary-wing", eta=0.8)
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..errors import InputError
from .generators import GENERATORS, generate
from .io import load_scenario
from .scenario import Scenario
from .sensor import Sensor


def open_instance(instance: str, seed: int = 0) -> Scenario:
    """A generated instance (``dense``, ``scattered``, ...: :data:`GENERATORS`) or a scenario file."""
    if instance in GENERATORS:
        return generate(instance, seed)
    try:
        exists = Path(instance).exists()
    except (OSError, ValueError):                  # a name the system refuses (too long, a NUL byte)
        exists = False
    if not exists:
        raise InputError("instance", str(instance)[:200], f"is neither {' nor '.join(GENERATORS)} nor an existing "
                                                          "file")
    return load_scenario(instance)


def parse_origin(text) -> tuple[float, float]:
    """``"LAT,LON"`` (degrees) or a ``(lat, lon)`` pair."""
    parts = text.split(",") if isinstance(text, str) else list(text)
    try:
        lat, lon = (float(v) for v in parts)
    except (TypeError, ValueError):
        raise InputError("origin", text, "must be LAT,LON in degrees, e.g. 54.1,7.6") from None
    return lat, lon


def with_overrides(sc: Scenario, *, platform: str | None = None, relocation_speed: float | None = None,
                   eta: float | None = None, fov_radius: float | None = None, sensor_w: float | None = None,
                   origin=None, cell_size_m: float | None = None, altitude_m: float | None = None,
                   speed_kn: float | None = None, particles=None) -> Scenario:
    """``sc`` with the platform kind, relocation speed, sensor (``eta`` with ``fov_radius`` or ``sensor_w``), geo
    section (``origin``, ``cell_size_m``, ``altitude_m``, ``speed_kn``) and particle cloud (a CSV path) changed;
    ``None`` leaves a field as it is.  Each value is checked where the scenario's own types check it."""
    plat = sc.platform
    if platform:
        plat = replace(plat, kind=platform)
    if relocation_speed:
        if relocation_speed <= plat.speed:
            raise InputError("relocation_speed", relocation_speed, f"must exceed the search speed {plat.speed}")
        plat = replace(plat, relocation_speed=relocation_speed)
    sensor = sc.sensor
    eta = sensor.eta if eta is None else eta
    if fov_radius and sensor_w:
        raise InputError("fov_radius", fov_radius, "give --fov-radius or --sensor-w, not both")
    if fov_radius:
        sensor = Sensor.from_fov_radius(fov_radius, eta)
    elif sensor_w:
        sensor = Sensor(sensor_w, eta)
    elif eta != sensor.eta:
        sensor = Sensor.from_fov_radius(sensor.fov_radius, eta)
    geo = _geo(sc, plat, origin, cell_size_m, altitude_m, speed_kn)
    sc = sc.replace(platform=plat, sensor=sensor, geo=geo)
    if particles:
        from .particles import read_particles

        cloud = read_particles(particles, sc.geo)
        sc = Scenario.from_particles(cloud, sc.shape, sc.cell_size, drift=sc.drift, sensor=sc.sensor,
                                     platform=sc.platform, name=sc.name, meta=sc.meta, geo=sc.geo)
    return sc


def _geo(sc: Scenario, plat, origin, cell_m, alt, kn):
    """The instance's geo section, or one made (or changed) by the origin, cell size, altitude and speed."""
    if origin is None and cell_m is None and alt is None and kn is None:
        return sc.geo
    from .geo import geo_from_dict, geo_to_dict

    d = geo_to_dict(sc.geo, sc.cell_size) if sc.geo is not None else {}
    if origin is not None:
        lat, lon = parse_origin(origin)
        d.pop("crs", None)
        d.pop("origin_xy", None)
        d["origin"] = {"lat": lat, "lon": lon}
    if "origin" not in d and "crs" not in d:
        raise InputError("origin", None, "is needed with --cell-size-m, --altitude-m or --speed-kn (the instance "
                                         "has no geo section)")
    if cell_m is not None:
        d["cell_size_m"] = cell_m
    d.setdefault("cell_size_m", sc.cell_size)
    if alt is not None:
        d["altitude_m"] = alt
    if kn is not None:
        d.pop("step_seconds", None)
        d["speed_kn"] = kn
    return geo_from_dict(d, sc.cell_size, plat.speed)


__all__ = ["open_instance", "parse_origin", "with_overrides"]
