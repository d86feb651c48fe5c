"""Instance files: a documented JSON format (docs/instance-format.md).

::

    {"format": "uavsearch-instance", "version": 1, "name": "dense-0",
     "grid": {"nx": 100, "ny": 100, "cell_size": 1.0},
     "prior": [[...nx floats...], ...ny rows...],       # prior[iy][ix], row 0 is south
     "drift": {"dx": 1, "dy": 0},                        # cells per step
     "sensor": {"W": 1.733, "eta": 0.5},                 # or {"fov_radius": 2.5, "eta": 0.5}
     "platform": {"kind": "fixed-wing", "speed": 4.0, "relocation_speed": "inf"},
     "meta": {...}}                                      # free-form, optional

Every field is checked on load and a bad one is reported by its path
(``sensor.eta``, ``grid.nx``, ``prior``).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any


from ..atomic import write_text_atomic
from ..errors import InputError
from .drift import Drift
from .geo import geo_from_dict, geo_to_dict
from .particles import ParticleCloud, read_particles
from .platform import Platform
from .scenario import Scenario, validate_prior
from .sensor import Sensor

FORMAT = "uavsearch-instance"
VERSION = 1


def scenario_to_dict(sc: Scenario) -> dict[str, Any]:
    if sc.particles is not None:
        raise InputError("particles", sc.name, "a particle scenario is kept as its particle file and an instance "
                                               "that names it (particles.file); it is not written as a map")
    ny, nx = sc.shape
    reloc = sc.platform.relocation_speed
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": sc.name,
        "grid": {"nx": nx, "ny": ny, "cell_size": sc.cell_size},
        "prior": sc.prior.tolist(),
        "drift": {"dx": sc.drift.dx, "dy": sc.drift.dy},
        "sensor": {"W": sc.sensor.W, "eta": sc.sensor.eta},
        "platform": {
            "kind": sc.platform.kind,
            "speed": sc.platform.speed,
            "relocation_speed": "inf" if math.isinf(reloc) else reloc,
        },
        "meta": sc.meta,
        **({"geo": geo_to_dict(sc.geo, sc.cell_size)} if sc.geo is not None else {}),
    }


#: An instance file larger than this is refused before it is read (a 2000 x 2000 map is about 80 MiB).
MAX_INSTANCE_BYTES = 256 * 2**20


def save_scenario(sc: Scenario, path: str | os.PathLike) -> Path:
    """Write ``sc`` as JSON, atomically."""
    return write_text_atomic(path, json.dumps(scenario_to_dict(sc)))


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Read and validate an instance file."""
    from .. import validate

    p = validate.input_file("instance", path, "JSON instance file (or dense | scattered)", MAX_INSTANCE_BYTES)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError("instance", str(p), f"cannot be read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise InputError("instance", str(p), f"is not UTF-8 text (byte {exc.start})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError("instance", str(p), f"is not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except RecursionError:
        raise InputError("instance", str(p), "is nested too deeply to be an instance file") from None
    return scenario_from_dict(data, base_dir=p.parent)


def scenario_from_dict(data: Any, base_dir: str | os.PathLike | None = None) -> Scenario:
    """A validated scenario; ``base_dir`` is where a ``particles.file`` named relative to the instance lives."""
    if not isinstance(data, dict):
        raise InputError("instance", type(data).__name__, "must be a JSON object")
    if data.get("format") != FORMAT:
        raise InputError("format", data.get("format"), f"must be {FORMAT!r}")
    if data.get("version") != VERSION:
        raise InputError("version", data.get("version"), f"must be {VERSION}")
    grid = _section(data, "grid")
    nx = _int(grid, "grid.nx", minimum=1)
    ny = _int(grid, "grid.ny", minimum=1)
    cell_size = _number(grid, "grid.cell_size", default=1.0)
    if "particles" in data and "prior" in data:
        raise InputError("prior", "with particles", "give the prior or a particle file, not both (the particles' "
                                                    "map at step 0 is the prior)")
    if "prior" not in data and "particles" not in data:
        raise InputError("prior", None, "is missing (or give particles.file)")
    prior = None
    if "prior" in data:
        prior = validate_prior(data["prior"])
        if prior.shape != (ny, nx):
            raise InputError("prior", f"shape {prior.shape}", f"must have grid.ny={ny} rows of grid.nx={nx} cells")
    drift = _section(data, "drift")
    sensor_d = _section(data, "sensor")
    if "fov_radius" in sensor_d and "W" in sensor_d:
        raise InputError("sensor", sorted(sensor_d), "give either W or fov_radius, not both")
    eta = _number(sensor_d, "sensor.eta", default=0.5)
    if "fov_radius" in sensor_d:
        sensor = Sensor.from_fov_radius(_number(sensor_d, "sensor.fov_radius"), eta)
    else:
        sensor = Sensor(W=_number(sensor_d, "sensor.W"), eta=eta)
    plat = _section(data, "platform")
    kind = plat.get("kind")
    if not isinstance(kind, str):
        raise InputError("platform.kind", kind, "is missing or not a string")
    platform = Platform(
        kind=kind,  # type: ignore[arg-type]
        speed=_number(plat, "platform.speed", default=4.0),
        relocation_speed=_number(plat, "platform.relocation_speed", default=math.inf, allow_inf=True),
    )
    meta = data.get("meta", {})
    if not isinstance(meta, dict):
        raise InputError("meta", type(meta).__name__, "must be a JSON object")
    name = data.get("name", "instance")
    if not isinstance(name, str):
        raise InputError("name", name, "must be a string")
    geo = geo_from_dict(data["geo"], cell_size, platform.speed) if "geo" in data else None
    if "sequence" in drift:
        if prior is None:
            raise InputError("drift.sequence", "with particles", "a drift sequence moves the prior; particles move "
                                                                 "themselves")
        from .particles import from_drift_sequence

        cloud = from_drift_sequence(prior, drift["sequence"], cell_size)
        return Scenario.from_particles(cloud, (ny, nx), cell_size, drift=Drift(0, 0), sensor=sensor, platform=platform,
                                       name=name, meta=meta, geo=geo)
    drift_ = Drift(_int(drift, "drift.dx", default=1), _int(drift, "drift.dy", default=0))
    if prior is None:
        part = _section(data, "particles")
        file = part.get("file")
        if not isinstance(file, str) or not file:
            raise InputError("particles.file", file, "must name a particle file (.csv or .nc)")
        group = part.get("group", True)
        if not isinstance(group, bool):
            raise InputError("particles.group", group, "must be true or false")
        path = Path(base_dir or ".") / file
        cloud = read_particles(path, geo)
        if not group:
            cloud = ParticleCloud(cloud.x, cloud.y, cloud.weight, group=False)
        return Scenario.from_particles(cloud, (ny, nx), cell_size, drift=drift_, sensor=sensor, platform=platform,
                                       name=name, meta=meta, geo=geo)
    return Scenario(
        prior=prior, cell_size=cell_size, geo=geo,
        drift=drift_, sensor=sensor, platform=platform, name=name, meta=meta,
    )


def _section(data: dict, key: str) -> dict:
    if key not in data:
        raise InputError(key, None, "is missing")
    value = data[key]
    if not isinstance(value, dict):
        raise InputError(key, value, "must be a JSON object")
    return value


_MISSING = object()


def _int(section: dict, path: str, default: Any = _MISSING, minimum: int | None = None) -> int:
    value = section.get(path.split(".")[-1], default)
    if value is _MISSING:
        raise InputError(path, None, "is missing")
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(path, value, "must be an integer")
    if minimum is not None and value < minimum:
        raise InputError(path, value, f"must be at least {minimum}")
    return value


def _number(section: dict, path: str, default: Any = _MISSING, allow_inf: bool = False) -> float:
    value = section.get(path.split(".")[-1], default)
    if value is _MISSING:
        raise InputError(path, None, "is missing")
    if allow_inf and value in ("inf", "Infinity"):
        return math.inf
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(path, value, "must be a number" + (' (or "inf")' if allow_inf else ""))
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        raise InputError(path, value, "must be finite")
    return value
